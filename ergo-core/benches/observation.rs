//! Time per call of the observation kernels (criterion), both presets, f32
//! and f64. Overloading torques are timed in single support on the right
//! foot (Pinocchio's reference quantity) and, for the whole body, also in
//! double support. `BENCHMARKS.md` records the results beside Pinocchio's;
//! `benches/compare.sh` runs both side by side.
//!
//! `cargo bench -p ergo-core --bench observation`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use ergo_core::Real;
use ergo_core::body::Side;
use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_core::body::kinematics::{Jacobian, Kinematics};
use ergo_core::body::model::BodyModel;
use ergo_core::body::presets::{sagittal, whole_body};
use ergo_core::observe::cop::Stance;
use ergo_core::real;
use nalgebra::Vector3;

mod workloads;
use workloads::*;

fn bench_preset<T: Real, const N: usize, const P: usize>(
    c: &mut Criterion,
    name: &str,
    model: &BodyModel<T, N>,
    double: Option<Stance>,
    axes: [bool; 3],
) {
    let p = posture::<T, N>(0);
    let mut g = c.benchmark_group(name);
    let mut kin = Kinematics::new(model);
    let mut jac = Jacobian::zeros();
    g.bench_function("bundle", |b| {
        b.iter(|| bundle(&mut kin, black_box(&p), &mut jac))
    });
    g.bench_function("fk_all_jacobians", |b| {
        b.iter(|| fk_all_jacobians(&mut kin, black_box(&p), &mut jac))
    });
    g.bench_function("com_jacobian", |b| {
        b.iter(|| com_with_jacobian(&mut kin, black_box(&p)))
    });
    kin.update(&p).expect("posture");
    let w = Overload::new(&kin, Stance::Single(Side::Right));
    g.bench_function("overloading", |b| b.iter(|| w.run(black_box(&kin))));
    if let Some(stance) = double {
        let w = Overload::new(&kin, stance);
        g.bench_function("overloading_double", |b| b.iter(|| w.run(black_box(&kin))));
    }
    let mut scratch = Kinematics::new(model);
    g.bench_function("overloading_from_q", |b| {
        b.iter(|| {
            scratch.update(black_box(&p)).expect("posture");
            w.run(&scratch)
        })
    });
    let mut filter = kalman::<T>();
    let sample = Vector3::new(real(0.01), real(0.0), real(1.0));
    g.bench_function("kalman_step", |b| {
        b.iter(|| filter.step(black_box(&sample)))
    });
    let id = Identify::<T, N, P>::new(model, axes);
    g.bench_function("identification_21", |b| {
        b.iter(|| id.run(black_box(&id.rows)))
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    let a64 = Anthropometry::<f64>::de_leva(Sex::Male, 75.0, 1.80).expect("anthropometry");
    let a32 = Anthropometry::<f32>::de_leva(Sex::Male, 75.0, 1.80).expect("anthropometry");
    let s64 = sagittal::model(&a64, Side::Right).expect("model");
    let s32 = sagittal::model(&a32, Side::Right).expect("model");
    let w64 = whole_body::model(&a64).expect("model");
    let w32 = whole_body::model(&a32).expect("model");
    let double = Some(Stance::Double);
    bench_preset::<f64, 5, 12>(c, "sagittal_f64", &s64, None, SAGITTAL_AXES);
    bench_preset::<f32, 5, 12>(c, "sagittal_f32", &s32, None, SAGITTAL_AXES);
    bench_preset::<f64, 23, 32>(c, "whole_body_f64", &w64, double, [true; 3]);
    bench_preset::<f32, 23, 32>(c, "whole_body_f32", &w32, double, [true; 3]);
}

criterion_group!(observation, benches);
criterion_main!(observation);
