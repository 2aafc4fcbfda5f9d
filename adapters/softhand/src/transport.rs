//! The master over a CAN peripheral through the `embedded-can` traits, so
//! firmware uses its own controller and Linux uses SocketCAN: with a
//! non-blocking peripheral ([`embedded_can::nb::Can`]) call
//! [`Driver::cycle`] once per control cycle; with a blocking one
//! ([`embedded_can::blocking::Can`]) call [`Driver::cycle_blocking`] and
//! feed received frames with [`Driver::receive_blocking`].

use embedded_can::Frame;
use heapless::Vec;

use crate::master::grasp::Command;
use crate::master::{MAX_TX, Master, Status};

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

/// The master on a CAN peripheral `C`.
#[derive(Debug)]
pub struct Driver<C> {
    can: C,
    master: Master,
    counters: LinkCounters,
}

impl<C> Driver<C> {
    /// The master `master` on `can`.
    pub const fn new(can: C, master: Master) -> Self {
        Self {
            can,
            master,
            counters: LinkCounters::ZERO,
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

    /// Gives the peripheral and the master back.
    pub fn into_parts(self) -> (C, Master) {
        (self.can, self.master)
    }

    /// Runs [`Master::cycle`] and converts its frames to the peripheral's
    /// frame type (counting those it cannot represent).
    fn outgoing<F: Frame>(&mut self, now_us: u64, command: Command) -> Vec<F, MAX_TX> {
        let mut out = Vec::new();
        for f in self.master.cycle(now_us, command) {
            match F::new(f.id(), f.data()) {
                // At most MAX_TX frames come from the master.
                Some(frame) => {
                    let _ = out.push(frame);
                }
                None => bump(&mut self.counters.unrepresentable),
            }
        }
        out
    }
}

impl<C: embedded_can::nb::Can> Driver<C> {
    /// One control cycle: drains up to [`MAX_RX_PER_CYCLE`] received frames
    /// into the master, runs [`Master::cycle`] and sends its frames; a full
    /// transmit mailbox drops the frame (counted), since the next cycle sends
    /// fresh data.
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
        for f in &self.outgoing::<C::Frame>(now_us, command) {
            match self.can.transmit(f) {
                Ok(_) => {}
                Err(nb::Error::WouldBlock) => bump(&mut self.counters.tx_busy),
                Err(nb::Error::Other(_)) => bump(&mut self.counters.tx_errors),
            }
        }
        self.master.status()
    }
}

impl<C: embedded_can::blocking::Can> Driver<C> {
    /// Runs [`Master::cycle`] and sends its frames, blocking until each is
    /// queued.
    pub fn cycle_blocking(&mut self, now_us: u64, command: Command) -> Status {
        for f in &self.outgoing::<C::Frame>(now_us, command) {
            if self.can.transmit(f).is_err() {
                bump(&mut self.counters.tx_errors);
            }
        }
        self.master.status()
    }

    /// Blocks for one frame and gives it to the master (call it from the
    /// receive task, or where the peripheral has signalled a frame).
    ///
    /// # Errors
    /// The peripheral's receive error (also counted).
    pub fn receive_blocking(&mut self, now_us: u64) -> Result<(), C::Error> {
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
}

#[cfg(test)]
mod test {
    use super::*;
    use crate::{CanFrame, HandConfig};

    /// A peripheral whose frames cannot carry data (to count the
    /// unrepresentable ones) and whose mailboxes are always full.
    #[derive(Debug, Default)]
    struct Full;

    #[derive(Debug)]
    struct Remote(CanFrame);

    impl Frame for Remote {
        fn new(id: impl Into<embedded_can::Id>, data: &[u8]) -> Option<Self> {
            CanFrame::new(id, data)
                .filter(|_| data.is_empty())
                .map(Remote)
        }
        fn new_remote(id: impl Into<embedded_can::Id>, dlc: usize) -> Option<Self> {
            CanFrame::new_remote(id, dlc).map(Remote)
        }
        fn is_extended(&self) -> bool {
            self.0.is_extended()
        }
        fn is_remote_frame(&self) -> bool {
            false
        }
        fn id(&self) -> embedded_can::Id {
            self.0.id()
        }
        fn dlc(&self) -> usize {
            0
        }
        fn data(&self) -> &[u8] {
            &[]
        }
    }

    impl embedded_can::nb::Can for Full {
        type Frame = Remote;
        type Error = embedded_can::ErrorKind;
        fn transmit(&mut self, _: &Remote) -> nb::Result<Option<Remote>, Self::Error> {
            Err(nb::Error::WouldBlock)
        }
        fn receive(&mut self) -> nb::Result<Remote, Self::Error> {
            Err(nb::Error::Other(embedded_can::ErrorKind::Overrun))
        }
    }

    #[test]
    fn peripheral_trouble_is_counted_and_bounded() {
        let master = Master::new(HandConfig::default()).expect("config");
        let mut d = Driver::new(Full, master);
        let _ = d.cycle(0, Command::Open);
        let c = *d.counters();
        // The receive errors stop at the per-cycle bound.
        assert_eq!(c.rx_errors, MAX_RX_PER_CYCLE as u32);
        assert_eq!(c.rx_backlog, 1);
        // The NMT reset and the heartbeat carry data: not representable.
        assert_eq!(c.unrepresentable, 2);
        assert_eq!(c.tx_busy, 0);
    }
}
