//! Instruction counts of the simulated worker's step under callgrind: the
//! workloads of `benches/worker.rs`, 500 steps (after 500 that settle the
//! body) counted inside `worker_icount::measure`; divide by 500.
//!
//! ```text
//! cargo bench -p ergo-hal-sim --bench worker_icount --no-run
//! valgrind --tool=callgrind --toggle-collect='worker_icount::measure*' \
//!     target/release/deps/worker_icount-<hash> tracking   # or resting
//! ```

use std::hint::black_box;

use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_hal_sim::worker::{Worker, WorkerConfig};
use nalgebra::{Vector2, Vector3};

const DT: f64 = 0.002;
const STEPS: usize = 500;

/// The measured region: callgrind counts only inside this function.
#[inline(never)]
fn measure<R>(f: impl FnOnce() -> R) -> R {
    black_box(f())
}

fn main() {
    let tracking = match std::env::args().skip(1).find(|a| a != "--bench").as_deref() {
        Some("tracking") => true,
        Some("resting") => false,
        _ => {
            println!("usage: worker_icount tracking|resting");
            return;
        }
    };
    let a = Anthropometry::de_leva(Sex::Male, 75.0, 1.80).expect("anthropometry");
    let mut w = Worker::new(WorkerConfig::default_for(a, Vector2::zeros())).expect("worker");
    let mut t = 0.0;
    for k in 0..2 * STEPS {
        t += DT;
        if tracking {
            // The part circles 10 cm around a point in front of the chest, once per second.
            let (s, c) = (std::f64::consts::TAU * t).sin_cos();
            w.set_hand_target(Some(Vector3::new(0.45 + 0.1 * c, -0.2, 1.0 + 0.1 * s)));
        }
        let mut step = || w.step(black_box(t), DT);
        if k < STEPS { step() } else { measure(step) }.expect("step");
    }
    println!("grip {:?}", w.grip().as_slice());
}
