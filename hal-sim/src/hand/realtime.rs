//! Runs a [`SimHand`] in its own thread at 1 kHz of wall-clock time, for a
//! master in another process (through the socketcand bridge).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::{self, JoinHandle};
use std::time::{Duration, Instant};

use super::slave::SimHand;

/// The step period.
const PERIOD: Duration = Duration::from_millis(1);

/// The hand's thread; dropping it stops the thread.
#[derive(Debug)]
pub struct RealTime {
    hand: Arc<Mutex<SimHand>>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl RealTime {
    /// Starts stepping `hand` every millisecond (late steps are not caught
    /// up one by one: the next step covers the elapsed time).
    #[must_use]
    pub fn start(hand: SimHand) -> Self {
        let hand = Arc::new(Mutex::new(hand));
        let stop = Arc::new(AtomicBool::new(false));
        let (h, s) = (Arc::clone(&hand), Arc::clone(&stop));
        let thread = thread::spawn(move || {
            let start = Instant::now();
            let mut next = start;
            while !s.load(Ordering::SeqCst) {
                let now_us = start.elapsed().as_micros() as u64;
                h.lock()
                    .unwrap_or_else(PoisonError::into_inner)
                    .step(now_us);
                next += PERIOD;
                let now = Instant::now();
                if next > now {
                    thread::sleep(next - now);
                } else {
                    next = now;
                }
            }
        });
        Self {
            hand,
            stop,
            thread: Some(thread),
        }
    }

    /// Runs `f` on the hand between two steps.
    pub fn with<R>(&self, f: impl FnOnce(&mut SimHand) -> R) -> R {
        f(&mut self.hand.lock().unwrap_or_else(PoisonError::into_inner))
    }
}

impl Drop for RealTime {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
