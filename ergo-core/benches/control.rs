//! Time per call of the robot-side control kernels (criterion): one cycle of
//! `Impedance::torques` for a 7-joint arm (Λ, two double diagonalisations,
//! the projected null-space torque), `damping_matrix` alone (6×6),
//! `PoseTrajectory::sample` and `external_wrench`, in f64 and f32.
//!
//! `cargo bench -p ergo-core --bench control`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use ergo_core::robot::contact_force::external_wrench;
use ergo_core::robot::impedance::damping_matrix;
use ergo_core::robot::trajectory::PoseTrajectory;
use ergo_core::{Real, real};

mod workloads;
use workloads::control::Cycle;

fn bench_scalar<T: Real>(c: &mut Criterion, name: &str) {
    let mut g = c.benchmark_group(name);
    let w = Cycle::<T>::new();
    let input = w.input();
    g.bench_function("impedance_torques_7", |b| {
        b.iter(|| w.imp.torques(black_box(&input)))
    });
    g.bench_function("damping_matrix_6", |b| {
        b.iter(|| damping_matrix(black_box(&w.k), black_box(&w.lambda), real(0.7)))
    });
    let traj = PoseTrajectory::new(w.actual, w.desired, real(2.0)).expect("trajectory");
    g.bench_function("trajectory_sample", |b| {
        b.iter(|| traj.sample(black_box(real(0.7))))
    });
    g.bench_function("external_wrench_7", |b| {
        b.iter(|| external_wrench(black_box(&w.j), black_box(&w.tau), real(0.0)))
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    bench_scalar::<f64>(c, "control_f64");
    bench_scalar::<f32>(c, "control_f32");
}

criterion_group!(control, benches);
criterion_main!(control);
