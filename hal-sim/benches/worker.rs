//! Time per call of the simulated worker's step (criterion): the posture
//! solve (at most 10 SQP iterations) and the lag, for a
//! worker tracking a moving part, and for one resting with no target.
//!
//! `cargo bench -p ergo-hal-sim --bench worker`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_hal_sim::worker::{Worker, WorkerConfig};
use nalgebra::{Vector2, Vector3};

const DT: f64 = 0.002;

fn worker() -> Worker {
    let a = Anthropometry::de_leva(Sex::Male, 75.0, 1.80).expect("anthropometry");
    Worker::new(WorkerConfig::default_for(a, Vector2::zeros())).expect("worker")
}

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("worker");
    let mut w = worker();
    let mut t = 0.0;
    g.bench_function("step_tracking", |b| {
        b.iter(|| {
            t += DT;
            // The part circles 10 cm around a point in front of the chest, once per second.
            let (s, c) = (std::f64::consts::TAU * t).sin_cos();
            w.set_hand_target(Some(Vector3::new(0.45 + 0.1 * c, -0.2, 1.0 + 0.1 * s)));
            w.step(black_box(t), DT)
        })
    });
    let mut w = worker();
    let mut t = 0.0;
    g.bench_function("step_resting", |b| {
        b.iter(|| {
            t += DT;
            w.step(black_box(t), DT)
        })
    });
    g.finish();
}

criterion_group!(worker_benches, benches);
criterion_main!(worker_benches);
