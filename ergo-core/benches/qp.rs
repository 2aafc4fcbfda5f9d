//! Time per QP solve (criterion): the n = 20, m = 40 problem cold and warm
//! and the hand-load QP (`workloads/qp.rs`), f64 and f32. `BENCHMARKS.md`
//! records the results; `benches/icount.rs` counts their instructions;
//! `benches/compare_qp.sh` runs ergo beside Clarabel, OSQP, QuadProg++ and
//! DAQP.
//!
//! `cargo bench -p ergo-core --bench qp`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use ergo_core::Real;
use ergo_core::real;
use nalgebra::SVector;

mod workloads;
use workloads::qp::*;

fn group<T: Real>(c: &mut Criterion, name: &str) {
    let mut g = c.benchmark_group(name);
    let mut qp = workspace::<T>();
    let data = problem::<T>(1);
    g.bench_function("cold_20x40", |b| b.iter(|| cold(&mut qp, black_box(&data))));
    // Warm re-solves alternating between the base linear term and a jitter
    // of it that changes the active set (as in `benches/icount.rs`).
    let (_, f, _, bu) = problem::<T>(0);
    let jitter = f + SVector::<T, N>::from_fn(|i, _| real(0.1 * ((i as f64) * 2.7).sin()));
    let mut qp = workspace::<T>();
    let mut flip = false;
    g.bench_function("warm_20x40", |b| {
        b.iter(|| {
            flip = !flip;
            warm(&mut qp, black_box(if flip { &jitter } else { &f }), &bu)
        })
    });
    g.bench_function("hand_load_4_built", |b| b.iter(hand_load_4::<T>));
    g.bench_function("hand_load_8_built", |b| b.iter(hand_load_8::<T>));
    let mut p = hand_load_8_workspace::<T>();
    g.bench_function("hand_load_8_cold", |b| {
        b.iter(|| hand_load_8_cold(black_box(&mut p)))
    });
    let mut p = hand_load_8_workspace::<T>();
    g.bench_function("hand_load_8_update", |b| {
        b.iter(|| hand_load_8_update(black_box(&mut p)))
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    group::<f64>(c, "qp_f64");
    group::<f32>(c, "qp_f32");
}

criterion_group!(qp, benches);
criterion_main!(qp);
