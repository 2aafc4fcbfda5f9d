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
use ergo_core::body::kinematics::Posture;
use ergo_core::body::presets::{sagittal, whole_body};
use ergo_core::decide::optimal_posture::{Optimizer, Problem};

mod workloads;
use workloads::posture::*;

type Group<'a> = BenchmarkGroup<'a, WallTime>;

/// A cold optimisation of `p` from `start`.
fn bench_cold<T: Real, const N: usize, const M: usize>(
    g: &mut Group<'_>,
    name: &str,
    start: &Posture<T, N>,
    p: &Problem<'_, T, N>,
    opt: &mut Optimizer<T, N, M>,
) {
    g.bench_function(name, |b| b.iter(|| cold(opt, p, black_box(start))));
}

/// Warm re-optimisations of `p`, the worker alternating between `start`
/// and `moved`.
fn bench_warm<T: Real, const N: usize, const M: usize>(
    g: &mut Group<'_>,
    [start, moved]: [&Posture<T, N>; 2],
    p: &Problem<'_, T, N>,
    opt: &mut Optimizer<T, N, M>,
) {
    let _ = cold(opt, p, start);
    let mut flip = false;
    g.bench_function("warm", |b| {
        b.iter(|| {
            flip = !flip;
            warm(opt, p, black_box(if flip { moved } else { start }))
        })
    });
}

fn benches(c: &mut Criterion) {
    let s = Sagittal::<f64>::new();
    let mut g = c.benchmark_group("posture_sagittal_f64");
    let (plain, seeded) = (s.problem(false), s.problem(true));
    let mut opt = optimizer::<f64, { sagittal::JOINTS }, SAGITTAL_ROWS>();
    bench_cold(&mut g, "cold", &s.start, &plain, &mut opt);
    bench_cold(&mut g, "cold_3_seeds", &s.start, &seeded, &mut opt);
    bench_warm(&mut g, [&s.start, &s.moved], &plain, &mut opt);
    g.finish();

    let s = Sagittal::<f32>::new();
    let mut g = c.benchmark_group("posture_sagittal_f32");
    let mut opt = optimizer::<f32, { sagittal::JOINTS }, SAGITTAL_ROWS>();
    bench_cold(&mut g, "cold", &s.start, &s.problem(false), &mut opt);
    g.finish();

    let w = WholeBody::<f64>::new();
    let mut g = c.benchmark_group("posture_whole_body_f64");
    g.sample_size(20);
    let plain = w.problem(false);
    let mut opt = optimizer::<f64, { whole_body::JOINTS }, WHOLE_BODY_ROWS>();
    bench_cold(&mut g, "cold", &w.start, &plain, &mut opt);
    bench_warm(&mut g, [&w.start, &w.moved], &plain, &mut opt);
    g.finish();
}

criterion_group!(posture, benches);
criterion_main!(posture);
