//! Time per posture optimisation (criterion): cold and warm, for the
//! sagittal and the whole-body problems (`workloads/posture.rs`).
//! `BENCHMARKS.md` records the results; `benches/icount.rs` counts their
//! instructions; `benches/compare_posture.sh` runs this beside scipy's SLSQP.
//!
//! `cargo bench -p ergo-core --bench posture`

use std::hint::black_box;

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, criterion_group, criterion_main};
use ergo_core::Real;
use ergo_core::body::presets::{sagittal, whole_body};
use ergo_core::decide::optimal_posture::{Optimizer, Problem};

mod workloads;
use workloads::posture::*;

type Group<'a> = BenchmarkGroup<'a, WallTime>;

/// A cold optimisation of `p` from the setup's start.
fn bench_cold<T: Real, const N: usize, const M: usize>(
    g: &mut Group<'_>,
    name: &str,
    s: &Setup<T, N>,
    p: &Problem<'_, T, N>,
    opt: &mut Optimizer<T, N, M>,
) {
    g.bench_function(name, |b| b.iter(|| cold(opt, p, black_box(&s.start))));
}

/// Warm re-optimisations of `p`, the worker alternating between the start
/// and the moved posture.
fn bench_warm<T: Real, const N: usize, const M: usize>(
    g: &mut Group<'_>,
    s: &Setup<T, N>,
    p: &Problem<'_, T, N>,
    opt: &mut Optimizer<T, N, M>,
) {
    let _ = cold(opt, p, &s.start);
    let mut flip = false;
    g.bench_function("warm", |b| {
        b.iter(|| {
            flip = !flip;
            warm(opt, p, black_box(if flip { &s.moved } else { &s.start }))
        })
    });
}

fn benches(c: &mut Criterion) {
    let s = Setup::<f64, { sagittal::JOINTS }>::sagittal();
    let mut g = c.benchmark_group("posture_sagittal_f64");
    let (plain, seeded) = (s.problem(false), s.problem(true));
    let mut opt = optimizer::<f64, { sagittal::JOINTS }, SAGITTAL_ROWS>();
    bench_cold(&mut g, "cold", &s, &plain, &mut opt);
    bench_cold(&mut g, "cold_3_seeds", &s, &seeded, &mut opt);
    bench_warm(&mut g, &s, &plain, &mut opt);
    g.finish();

    let s = Setup::<f32, { sagittal::JOINTS }>::sagittal();
    let mut g = c.benchmark_group("posture_sagittal_f32");
    let mut opt = optimizer::<f32, { sagittal::JOINTS }, SAGITTAL_ROWS>();
    bench_cold(&mut g, "cold", &s, &s.problem(false), &mut opt);
    g.finish();

    let w = Setup::<f64, { whole_body::JOINTS }>::whole_body();
    let mut g = c.benchmark_group("posture_whole_body_f64");
    g.sample_size(20);
    let plain = w.problem(false);
    let mut opt = optimizer::<f64, { whole_body::JOINTS }, WHOLE_BODY_ROWS>();
    bench_cold(&mut g, "cold", &w, &plain, &mut opt);
    bench_warm(&mut g, &w, &plain, &mut opt);
    g.finish();
}

criterion_group!(posture, benches);
criterion_main!(posture);
