//! Time per call of the LBR iiwa 14 kernels (criterion): forward kinematics,
//! Jacobian, mass matrix, gravity torques, Coriolis torques and inverse
//! kinematics from a seed 0.1 rad away, in f64 and f32.
//!
//! `cargo bench -p ergo-core --bench iiwa`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use ergo_core::{Real, real};
use nalgebra::Vector3;

mod workloads;
use workloads::control::Lbr;

fn bench_scalar<T: Real>(c: &mut Criterion, name: &str) {
    let mut g = c.benchmark_group(name);
    let Lbr {
        arm,
        q,
        qd,
        target,
        seed,
        settings,
    } = Lbr::<T>::new();
    let gravity = Vector3::new(T::zero(), T::zero(), real(-9.81));
    g.bench_function("forward_kinematics", |b| {
        b.iter(|| arm.forward_kinematics(black_box(&q)))
    });
    g.bench_function("jacobian", |b| b.iter(|| arm.jacobian(black_box(&q))));
    g.bench_function("mass_matrix", |b| b.iter(|| arm.mass_matrix(black_box(&q))));
    g.bench_function("gravity_torques", |b| {
        b.iter(|| arm.gravity_torques(black_box(&q), &gravity))
    });
    g.bench_function("coriolis_torques", |b| {
        b.iter(|| arm.coriolis_torques(black_box(&q), black_box(&qd)))
    });
    g.bench_function("inverse_kinematics_near_seed", |b| {
        b.iter(|| arm.inverse_kinematics(black_box(&target), black_box(&seed), &settings))
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    bench_scalar::<f64>(c, "iiwa_f64");
    bench_scalar::<f32>(c, "iiwa_f32");
}

criterion_group!(iiwa, benches);
criterion_main!(iiwa);
