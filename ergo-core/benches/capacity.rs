//! Time per call of the capacity kernels (criterion): manipulability of a
//! 6×7 and a 3×4 Jacobian, muscular manipulability of the ten-muscle arm, a
//! fatigue step of 20 joints, the workspace scan. `BENCHMARKS.md` records
//! the results; `benches/icount.rs` counts their instructions.
//!
//! `cargo bench -p ergo-core --bench capacity`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};

mod workloads;
use workloads::capacity::*;

fn bench_scalar<T: ergo_core::Real>(c: &mut Criterion, name: &str) {
    let mut g = c.benchmark_group(name);
    let (j67, j34) = (jacobian_6x7::<T>(), jacobian_3x4::<T>());
    g.bench_function("manipulability_6x7", |b| {
        b.iter(|| manipulability(black_box(&j67)))
    });
    g.bench_function("manipulability_3x4", |b| {
        b.iter(|| manipulability(black_box(&j34)))
    });
    let arm = Arm::<T>::new();
    let mut kin = arm.kinematics();
    g.bench_function("muscular_manipulability", |b| {
        b.iter(|| arm.muscular(&mut kin, black_box(&arm.posture)))
    });
    let mut f = Fatigue20::<T>::new();
    g.bench_function("fatigue_step_20", |b| {
        b.iter(|| f.step(black_box(ergo_core::real(0.01))))
    });
    g.sample_size(10);
    g.bench_function("workspace_scan", |b| b.iter(|| arm.scan(&mut kin)));
    g.finish();
}

fn benches(c: &mut Criterion) {
    bench_scalar::<f64>(c, "capacity_f64");
    bench_scalar::<f32>(c, "capacity_f32");
}

criterion_group!(capacity, benches);
criterion_main!(capacity);
