//! An in-process CAN bus: every [`Port`] sees the frames the other ports
//! send, in order, through the `embedded-can` blocking and `nb` traits.
//!
//! It stands in for the wire where the machine has no kernel CAN (fact sheet
//! `softhand-can.md`, section 4). Like a CAN controller without self
//! reception, a port does not receive its own frames. Each port's receive
//! queue holds [`QUEUE_LEN`] frames; a frame arriving at a full queue is lost
//! and the next receive reports [`BusError::Overrun`], as a controller does.

use std::collections::VecDeque;
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::time::Duration;

use ergo_softhand::CanFrame;

/// Frames one port's receive queue holds.
pub const QUEUE_LEN: usize = 1024;

/// Errors of a port.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BusError {
    /// Frames were lost because this port's queue was full.
    Overrun,
}

impl std::fmt::Display for BusError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("frames lost: the port's receive queue was full")
    }
}

impl std::error::Error for BusError {}

impl embedded_can::Error for BusError {
    fn kind(&self) -> embedded_can::ErrorKind {
        embedded_can::ErrorKind::Overrun
    }
}

#[derive(Debug, Default)]
struct Queue {
    frames: VecDeque<CanFrame>,
    overrun: bool,
}

#[derive(Debug, Default)]
struct Shared {
    queues: Vec<Queue>,
}

/// The bus; clone it freely, every clone is the same bus.
#[derive(Clone, Debug, Default)]
pub struct Bus {
    inner: Arc<(Mutex<Shared>, Condvar)>,
}

impl Bus {
    /// An empty bus.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Attaches a new port.
    #[must_use]
    pub fn port(&self) -> Port {
        let mut shared = self.lock();
        shared.queues.push(Queue {
            frames: VecDeque::with_capacity(QUEUE_LEN),
            overrun: false,
        });
        Port {
            bus: self.clone(),
            index: shared.queues.len() - 1,
        }
    }

    fn lock(&self) -> MutexGuard<'_, Shared> {
        // A panicking test thread must not take the bus down with it.
        self.inner.0.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// One node's connection to the [`Bus`].
#[derive(Debug)]
pub struct Port {
    bus: Bus,
    index: usize,
}

impl Port {
    /// Sends `frame` to every other port.
    pub fn send(&self, frame: &CanFrame) {
        let mut shared = self.bus.lock();
        for (i, q) in shared.queues.iter_mut().enumerate() {
            if i == self.index {
                continue;
            }
            if q.frames.len() == QUEUE_LEN {
                q.overrun = true;
            } else {
                q.frames.push_back(*frame);
            }
        }
        drop(shared);
        self.bus.inner.1.notify_all();
    }

    /// The number of frames waiting in this port's queue.
    #[must_use]
    pub fn pending(&self) -> usize {
        self.bus.lock().queues[self.index].frames.len()
    }

    /// The next received frame, if any.
    ///
    /// # Errors
    /// [`BusError::Overrun`] once after frames were lost.
    pub fn try_receive(&self) -> Result<Option<CanFrame>, BusError> {
        let mut shared = self.bus.lock();
        let q = &mut shared.queues[self.index];
        if q.overrun {
            q.overrun = false;
            return Err(BusError::Overrun);
        }
        Ok(q.frames.pop_front())
    }

    /// Waits up to `timeout` for a frame.
    ///
    /// # Errors
    /// [`BusError::Overrun`] once after frames were lost.
    pub fn receive_timeout(&self, timeout: Duration) -> Result<Option<CanFrame>, BusError> {
        let (lock, cvar) = &*self.bus.inner;
        let guard = lock.lock().unwrap_or_else(PoisonError::into_inner);
        let (mut shared, _) = cvar
            .wait_timeout_while(guard, timeout, |s| {
                let q = &s.queues[self.index];
                q.frames.is_empty() && !q.overrun
            })
            .unwrap_or_else(PoisonError::into_inner);
        let q = &mut shared.queues[self.index];
        if q.overrun {
            q.overrun = false;
            return Err(BusError::Overrun);
        }
        Ok(q.frames.pop_front())
    }
}

impl embedded_can::nb::Can for Port {
    type Frame = CanFrame;
    type Error = BusError;

    fn transmit(&mut self, frame: &CanFrame) -> nb::Result<Option<CanFrame>, BusError> {
        self.send(frame);
        Ok(None)
    }

    fn receive(&mut self) -> nb::Result<CanFrame, BusError> {
        match self.try_receive() {
            Ok(Some(f)) => Ok(f),
            Ok(None) => Err(nb::Error::WouldBlock),
            Err(e) => Err(nb::Error::Other(e)),
        }
    }
}

impl embedded_can::blocking::Can for Port {
    type Frame = CanFrame;
    type Error = BusError;

    fn transmit(&mut self, frame: &CanFrame) -> Result<(), BusError> {
        self.send(frame);
        Ok(())
    }

    fn receive(&mut self) -> Result<CanFrame, BusError> {
        loop {
            if let Some(f) = self.receive_timeout(Duration::from_secs(3600))? {
                return Ok(f);
            }
        }
    }
}

#[cfg(test)]
mod test {
    use super::*;
    use embedded_can::nb::Can as _;

    fn frame(id: u16) -> CanFrame {
        CanFrame::standard(id, &[1, 2]).expect("frame")
    }

    #[test]
    fn others_receive_in_order_and_not_the_sender() {
        let bus = Bus::new();
        let (mut a, mut b, mut c) = (bus.port(), bus.port(), bus.port());
        assert!(a.transmit(&frame(0x100)).is_ok());
        assert!(a.transmit(&frame(0x101)).is_ok());
        assert_eq!(b.receive(), Ok(frame(0x100)));
        assert_eq!(b.receive(), Ok(frame(0x101)));
        assert_eq!(c.receive(), Ok(frame(0x100)));
        assert_eq!(a.receive(), Err(nb::Error::WouldBlock));
        assert_eq!(b.receive_timeout(Duration::from_millis(1)), Ok(None));
    }

    #[test]
    fn a_full_queue_reports_overrun_once() {
        let bus = Bus::new();
        let (a, b) = (bus.port(), bus.port());
        for _ in 0..QUEUE_LEN + 3 {
            a.send(&frame(0x200));
        }
        assert_eq!(b.try_receive(), Err(BusError::Overrun));
        assert_eq!(b.try_receive(), Ok(Some(frame(0x200))));
    }

    #[test]
    fn blocking_receive_wakes_on_a_frame() {
        let bus = Bus::new();
        let a = bus.port();
        let mut b = bus.port();
        let t = std::thread::spawn(move || embedded_can::blocking::Can::receive(&mut b));
        a.send(&frame(0x300));
        assert_eq!(t.join().expect("thread"), Ok(frame(0x300)));
    }
}
