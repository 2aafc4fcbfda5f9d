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

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("capacity_f64");
    let (j67, j34) = (jacobian_6x7::<f64>(), jacobian_3x4::<f64>());
    g.bench_function("manipulability_6x7", |b| {
        b.iter(|| manipulability(black_box(&j67)))
    });
    g.bench_function("manipulability_3x4", |b| {
        b.iter(|| manipulability(black_box(&j34)))
    });
    let arm = Arm::<f64>::new();
    let mut kin = arm.kinematics();
    g.bench_function("muscular_manipulability", |b| {
        b.iter(|| arm.muscular(&mut kin, black_box(&arm.posture)))
    });
    let mut f = Fatigue20::<f64>::new();
    g.bench_function("fatigue_step_20", |b| b.iter(|| f.step(black_box(0.01))));
    g.sample_size(10);
    g.bench_function("workspace_scan", |b| b.iter(|| arm.scan(&mut kin)));
    g.finish();
    let mut g = c.benchmark_group("capacity_f32");
    let (j67, j34) = (jacobian_6x7::<f32>(), jacobian_3x4::<f32>());
    g.bench_function("manipulability_6x7", |b| {
        b.iter(|| manipulability(black_box(&j67)))
    });
    g.bench_function("manipulability_3x4", |b| {
        b.iter(|| manipulability(black_box(&j34)))
    });
    let arm = Arm::<f32>::new();
    let mut kin = arm.kinematics();
    g.bench_function("muscular_manipulability", |b| {
        b.iter(|| arm.muscular(&mut kin, black_box(&arm.posture)))
    });
    let mut f = Fatigue20::<f32>::new();
    g.bench_function("fatigue_step_20", |b| b.iter(|| f.step(black_box(0.01))));
    g.sample_size(10);
    g.bench_function("workspace_scan", |b| b.iter(|| arm.scan(&mut kin)));
    g.finish();
}

criterion_group!(capacity, benches);
criterion_main!(capacity);
