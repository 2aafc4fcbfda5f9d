//! The master over a CAN peripheral: the `embedded-can` non-blocking
//! ([`NbDriver`]) and blocking ([`BlockingDriver`]) traits, so firmware uses
//! its own controller and Linux uses SocketCAN.

use embedded_can::Frame;

use crate::frame::CanFrame;
use crate::master::grasp::Command;
use crate::master::{Master, Status};

/// Frames drained from the receive queue in one cycle, at most: a bound on
/// the cycle's work when the bus is flooded.
pub const MAX_RX_PER_CYCLE: usize = 32;

/// Transport-level counters; all saturate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LinkCounters {
    /// Receive errors the peripheral reported (overrun, bus errors).
    pub rx_errors: u32,
    /// Transmit errors the peripheral reported.
    pub tx_errors: u32,
    /// Frames not sent because the transmit mailboxes were full; the next
    /// cycle sends fresh data instead.
    pub tx_busy: u32,
    /// Frames the peripheral's frame type could not represent.
    pub unrepresentable: u32,
    /// Cycles that left frames in the receive queue after
    /// [`MAX_RX_PER_CYCLE`].
    pub rx_backlog: u32,
}

impl LinkCounters {
    /// All counters at zero.
    pub const ZERO: Self = Self {
        rx_errors: 0,
        tx_errors: 0,
        tx_busy: 0,
        unrepresentable: 0,
        rx_backlog: 0,
    };
}

fn bump(c: &mut u32) {
    *c = c.saturating_add(1);
}

/// The master on a non-blocking CAN peripheral.
#[derive(Debug)]
pub struct NbDriver<C> {
    can: C,
    master: Master,
    counters: LinkCounters,
}

impl<C: embedded_can::nb::Can> NbDriver<C> {
    /// The master `master` on `can`.
    pub const fn new(can: C, master: Master) -> Self {
        Self {
            can,
            master,
            counters: LinkCounters::ZERO,
        }
    }

    /// One control cycle: drains up to [`MAX_RX_PER_CYCLE`] received frames
    /// into the master, runs [`Master::cycle`] and sends its frames.
    pub fn cycle(&mut self, now_us: u64, command: Command) -> Status {
        let mut drained = 0;
        loop {
            if drained == MAX_RX_PER_CYCLE {
                bump(&mut self.counters.rx_backlog);
                break;
            }
            match self.can.receive() {
                Ok(f) => self.master.on_frame(&f, now_us),
                Err(nb::Error::WouldBlock) => break,
                Err(nb::Error::Other(_)) => bump(&mut self.counters.rx_errors),
            }
            drained += 1;
        }
        let frames: heapless::Vec<CanFrame, { crate::master::MAX_TX }> =
            self.master.cycle(now_us, command).iter().copied().collect();
        for f in &frames {
            let Some(out) = C::Frame::new(f.id(), f.data()) else {
                bump(&mut self.counters.unrepresentable);
                continue;
            };
            match self.can.transmit(&out) {
                Ok(_) => {}
                Err(nb::Error::WouldBlock) => bump(&mut self.counters.tx_busy),
                Err(nb::Error::Other(_)) => bump(&mut self.counters.tx_errors),
            }
        }
        self.master.status()
    }

    /// The master.
    pub const fn master(&self) -> &Master {
        &self.master
    }

    /// The master, to reset it.
    pub const fn master_mut(&mut self) -> &mut Master {
        &mut self.master
    }

    /// The transport counters.
    pub const fn counters(&self) -> &LinkCounters {
        &self.counters
    }

    /// The peripheral.
    pub const fn can(&self) -> &C {
        &self.can
    }

    /// Gives the peripheral and the master back.
    pub fn into_parts(self) -> (C, Master) {
        (self.can, self.master)
    }
}

/// The master on a blocking CAN peripheral: [`BlockingDriver::cycle`] sends,
/// [`BlockingDriver::receive`] waits for one frame (call it from the receive
/// task, or where the peripheral has signalled a frame).
#[derive(Debug)]
pub struct BlockingDriver<C> {
    can: C,
    master: Master,
    counters: LinkCounters,
}

impl<C: embedded_can::blocking::Can> BlockingDriver<C> {
    /// The master `master` on `can`.
    pub const fn new(can: C, master: Master) -> Self {
        Self {
            can,
            master,
            counters: LinkCounters::ZERO,
        }
    }

    /// Runs [`Master::cycle`] and sends its frames, blocking until each is
    /// queued.
    pub fn cycle(&mut self, now_us: u64, command: Command) -> Status {
        let frames: heapless::Vec<CanFrame, { crate::master::MAX_TX }> =
            self.master.cycle(now_us, command).iter().copied().collect();
        for f in &frames {
            match C::Frame::new(f.id(), f.data()) {
                Some(out) => {
                    if self.can.transmit(&out).is_err() {
                        bump(&mut self.counters.tx_errors);
                    }
                }
                None => bump(&mut self.counters.unrepresentable),
            }
        }
        self.master.status()
    }

    /// Blocks for one frame and gives it to the master.
    ///
    /// # Errors
    /// The peripheral's receive error (also counted).
    pub fn receive(&mut self, now_us: u64) -> Result<(), C::Error> {
        match self.can.receive() {
            Ok(f) => {
                self.master.on_frame(&f, now_us);
                Ok(())
            }
            Err(e) => {
                bump(&mut self.counters.rx_errors);
                Err(e)
            }
        }
    }

    /// The master.
    pub const fn master(&self) -> &Master {
        &self.master
    }

    /// The master, to reset it.
    pub const fn master_mut(&mut self) -> &mut Master {
        &mut self.master
    }

    /// The transport counters.
    pub const fn counters(&self) -> &LinkCounters {
        &self.counters
    }

    /// The peripheral.
    pub const fn can(&self) -> &C {
        &self.can
    }
}
