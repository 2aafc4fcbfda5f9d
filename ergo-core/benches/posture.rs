//! Time per posture optimisation (criterion): cold and warm, for the
//! sagittal and the whole-body problems (`workloads/posture.rs`).
//! `BENCHMARKS.md` records the results; `benches/icount.rs` counts their
//! instructions; `benches/compare_posture.sh` runs this beside scipy's SLSQP.
//!
//! `cargo bench -p ergo-core --bench posture`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use ergo_core::presets::{sagittal, whole_body};

mod workloads;
use workloads::posture::*;

fn benches(c: &mut Criterion) {
    let s = Setup::<f64, { sagittal::JOINTS }>::sagittal();
    let mut g = c.benchmark_group("posture_sagittal_f64");
    let (plain, seeded) = (s.problem(false), s.problem(true));
    let mut opt = optimizer::<f64, { sagittal::JOINTS }, SAGITTAL_ROWS>();
    g.bench_function("cold", |b| {
        b.iter(|| cold(&mut opt, &plain, black_box(&s.start)))
    });
    g.bench_function("cold_3_seeds", |b| {
        b.iter(|| cold(&mut opt, &seeded, black_box(&s.start)))
    });
    let _ = cold(&mut opt, &plain, &s.start);
    let mut flip = false;
    g.bench_function("warm", |b| {
        b.iter(|| {
            flip = !flip;
            warm(
                &mut opt,
                &plain,
                black_box(if flip { &s.moved } else { &s.start }),
            )
        })
    });
    g.finish();

    let s = Setup::<f32, { sagittal::JOINTS }>::sagittal();
    let mut g = c.benchmark_group("posture_sagittal_f32");
    let plain = s.problem(false);
    let mut opt = optimizer::<f32, { sagittal::JOINTS }, SAGITTAL_ROWS>();
    g.bench_function("cold", |b| {
        b.iter(|| cold(&mut opt, &plain, black_box(&s.start)))
    });
    g.finish();

    let w = Setup::<f64, { whole_body::JOINTS }>::whole_body();
    let mut g = c.benchmark_group("posture_whole_body_f64");
    g.sample_size(20);
    let plain = w.problem(false);
    let mut opt = optimizer::<f64, { whole_body::JOINTS }, WHOLE_BODY_ROWS>();
    g.bench_function("cold", |b| {
        b.iter(|| cold(&mut opt, &plain, black_box(&w.start)))
    });
    let _ = cold(&mut opt, &plain, &w.start);
    let mut flip = false;
    g.bench_function("warm", |b| {
        b.iter(|| {
            flip = !flip;
            warm(
                &mut opt,
                &plain,
                black_box(if flip { &w.moved } else { &w.start }),
            )
        })
    });
    g.finish();
}

criterion_group!(posture, benches);
criterion_main!(posture);
