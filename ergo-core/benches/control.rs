//! Time per call of the robot-side control kernels (criterion): one cycle of
//! `Impedance::torques` for a 7-joint arm (Λ, two double diagonalisations,
//! the projected null-space torque), `damping_matrix` alone (6×6),
//! `PoseTrajectory::sample` and `external_wrench`, in f64 and f32.
//!
//! `cargo bench -p ergo-core --bench control`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use ergo_core::robot::contact_force::external_wrench;
use ergo_core::robot::impedance::{
    Impedance, ImpedanceGains, ImpedanceInput, cartesian_inertia, damping_matrix,
};
use ergo_core::robot::trajectory::PoseTrajectory;
use ergo_core::{Real, real};
use nalgebra::{Isometry3, SMatrix, SVector, Translation3, UnitQuaternion, Vector3};

/// A well-conditioned 6×7 Jacobian and an SPD 7×7 mass matrix of LBR-like
/// magnitude (deterministic).
fn arm<T: Real>() -> (SMatrix<T, 6, 7>, SMatrix<T, 7, 7>) {
    let j = SMatrix::from_fn(|r, c| {
        real::<T>(if r == c {
            0.8
        } else {
            0.1 * ((r * 7 + c) % 5) as f64 - 0.2
        })
    });
    let a = SMatrix::<T, 7, 7>::from_fn(|r, c| real(0.3 * ((r * 3 + c * 5) % 7) as f64 / 7.0));
    let m = a * a.transpose() + SMatrix::identity() * real::<T>(0.5);
    (j, m)
}

fn pose<T: Real>(x: f64, angle: f64) -> Isometry3<T> {
    Isometry3::from_parts(
        Translation3::new(real(0.5 + x), real(0.1), real(0.4)),
        UnitQuaternion::from_scaled_axis(Vector3::new(real(angle), real(0.0), real(0.5 * angle))),
    )
}

fn bench_scalar<T: Real>(c: &mut Criterion, name: &str) {
    let mut g = c.benchmark_group(name);
    let (j, m) = arm::<T>();
    let (actual, desired) = (pose::<T>(0.0, 0.1), pose::<T>(0.02, 0.15));
    let twist = SVector::<T, 6>::from_element(real(0.01));
    let q = SVector::<T, 7>::from_fn(|i, _| real(0.1 * i as f64));
    let qd = SVector::<T, 7>::from_element(real(0.05));
    let q_null = SVector::<T, 7>::zeros();
    let imp = Impedance::<T, 7>::new(ImpedanceGains::default()).expect("gains");
    let input = ImpedanceInput {
        jacobian: &j,
        mass_matrix: &m,
        actual: &actual,
        desired: &desired,
        desired_twist: &twist,
        q: &q,
        qd: &qd,
        q_null: &q_null,
    };
    g.bench_function("impedance_torques_7", |b| {
        b.iter(|| imp.torques(black_box(&input)))
    });
    let lambda = cartesian_inertia(&j, &m).expect("Λ");
    let k = ImpedanceGains::<T>::default().stiffness();
    g.bench_function("damping_matrix_6", |b| {
        b.iter(|| damping_matrix(black_box(&k), black_box(&lambda), real(0.7)))
    });
    let traj = PoseTrajectory::new(actual, desired, real(2.0)).expect("trajectory");
    g.bench_function("trajectory_sample", |b| {
        b.iter(|| traj.sample(black_box(real(0.7))))
    });
    let tau = SVector::<T, 7>::from_fn(|i, _| real(i as f64 - 3.0));
    g.bench_function("external_wrench_7", |b| {
        b.iter(|| external_wrench(black_box(&j), black_box(&tau), real(0.0)))
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    bench_scalar::<f64>(c, "control_f64");
    bench_scalar::<f32>(c, "control_f32");
}

criterion_group!(control, benches);
criterion_main!(control);
