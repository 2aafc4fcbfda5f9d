//! The CoM Kalman filter and the support polygon.

use ergo_core::body::Side;
use ergo_core::body::kinematics::{Kinematics, Posture};
use ergo_core::observe::cop::Stance;
use ergo_core::observe::kalman::{ComFilter, KalmanSettings};
use ergo_core::observe::polygon::SupportPolygon;
use ergo_core::{Error, Input};
use ergo_tests::subject;
use nalgebra::{Vector2, Vector3};
use proptest::prelude::*;

/// p(t) = p0 + v0 t + ½ a t²
fn quadratic(t: f64) -> Vector3<f64> {
    let (p0, v0, a) = (
        Vector3::new(0.1, -0.2, 0.95),
        Vector3::new(0.3, 0.1, -0.05),
        Vector3::new(0.8, -0.4, 0.2),
    );
    p0 + v0 * t + a * (0.5 * t * t)
}

#[test]
fn converges_on_a_quadratic_trajectory() {
    let mut f = ComFilter::new(KalmanSettings::new(120.0)).expect("filter");
    let mut est = f.step(&quadratic(0.0)).expect("first");
    for k in 1..=600 {
        est = f.step(&quadratic(k as f64 / 120.0)).expect("step");
    }
    let t = 5.0;
    assert!(
        (est.position - quadratic(t)).norm() < 1e-6,
        "{:?}",
        est.position
    );
    let v = Vector3::new(0.3, 0.1, -0.05) + Vector3::new(0.8, -0.4, 0.2) * t;
    assert!(
        (est.velocity - v).norm() < 1e-3,
        "velocity {:?} vs {v:?}",
        est.velocity
    );
    assert!(
        (est.acceleration - Vector3::new(0.8, -0.4, 0.2)).norm() < 1e-2,
        "acc {:?}",
        est.acceleration
    );
}

#[test]
fn converges_on_a_noisy_quadratic_trajectory() {
    // Deterministic ±1 mm noise (a sawtooth of period 7 samples).
    let mut f = ComFilter::new(KalmanSettings::new(120.0)).expect("filter");
    let mut worst = 0.0f64;
    for k in 0..1200 {
        let noise = ((k % 7) as f64 / 3.0 - 1.0) * 1e-3;
        let est = f
            .step(&(quadratic(k as f64 / 120.0) + Vector3::repeat(noise)))
            .expect("step");
        if k > 600 {
            worst = worst.max((est.acceleration - Vector3::new(0.8, -0.4, 0.2)).norm());
        }
    }
    assert!(worst < 1.0, "acceleration error {worst}");
}

#[test]
fn refuses_bad_settings_and_samples() {
    let mut s = KalmanSettings::<f64>::new(120.0);
    s.sample_rate = 0.0;
    assert_eq!(
        ComFilter::new(s).err(),
        Some(Error::NotPositive(Input::Filter("sample_rate")))
    );
    let mut s = KalmanSettings::<f64>::new(120.0);
    s.position_variance = f64::NAN;
    assert_eq!(
        ComFilter::new(s).err(),
        Some(Error::NotFinite(Input::Filter("position_variance")))
    );
    let mut f = ComFilter::new(KalmanSettings::new(100.0)).expect("filter");
    f.step(&Vector3::new(0.0, 0.0, 1.0)).expect("first");
    let before = f;
    assert_eq!(
        f.step(&Vector3::new(f64::NAN, 0.0, 1.0)).err(),
        Some(Error::NotFinite(Input::Measurement))
    );
    assert_eq!(f, before, "a refused sample must not change the state");
}

#[test]
fn f32_filter_tracks_the_f64_filter() {
    let mut a = ComFilter::<f64>::new(KalmanSettings::new(120.0)).expect("filter");
    let mut b = ComFilter::<f32>::new(KalmanSettings::new(120.0)).expect("filter");
    for k in 0..600 {
        let p = quadratic(k as f64 / 120.0);
        let ea = a.step(&p).expect("f64");
        let eb = b.step(&p.cast::<f32>()).expect("f32");
        if k > 100 {
            assert!((ea.position - eb.position.cast::<f64>()).norm() < 1e-4);
            assert!((ea.acceleration - eb.acceleration.cast::<f64>()).norm() < 5e-2);
        }
    }
}

#[test]
fn feet_polygons_of_the_neutral_stance() {
    let model = subject::whole_body::<f64>().expect("model");
    let kin = Kinematics::compute(&model, &Posture::zero()).expect("posture");
    let both = SupportPolygon::<f64>::of_feet(&kin, Stance::Double).expect("polygon");
    let a = subject::anthropometry::<f64>().expect("anthropometry");
    // Two parallel soles side by side: one rectangle spanning both.
    let width = 2.0 * (a.hip_half_spacing + a.foot_half_width);
    assert!((both.area() - width * a.foot.length).abs() < 1e-12);
    assert_eq!(both.vertices().len(), 4);
    let com = kin.com().xy();
    assert!(
        both.signed_distance(&com) < 0.0,
        "the neutral CoM lies inside"
    );
    let right = SupportPolygon::<f64>::of_feet(&kin, Stance::Single(Side::Right)).expect("polygon");
    assert!(right.signed_distance(&com) > 0.0, "but outside one foot");
    assert!((right.signed_distance(&com) - (a.hip_half_spacing - a.foot_half_width)).abs() < 1e-12);
    let sag = subject::sagittal::<f64>().expect("model");
    let kin = Kinematics::compute(&sag, &Posture::zero()).expect("posture");
    assert!(
        SupportPolygon::<f64>::of_feet(&kin, Stance::Double).is_err(),
        "the sagittal model has one foot"
    );
}

#[test]
fn degenerate_and_oversized_point_sets_are_refused() {
    let line = [
        Vector2::new(0.0, 0.0),
        Vector2::new(1.0, 1.0),
        Vector2::new(2.0, 2.0),
    ];
    assert_eq!(
        SupportPolygon::<f64>::hull(&line).err(),
        Some(Error::DegenerateSupport)
    );
    let many = [Vector2::new(0.0, 0.0); 9];
    assert_eq!(
        SupportPolygon::<f64>::hull(&many).err(),
        Some(Error::Capacity { capacity: 8 })
    );
    let nan = [
        Vector2::new(f64::NAN, 0.0),
        Vector2::new(1.0, 0.0),
        Vector2::new(0.0, 1.0),
    ];
    assert_eq!(
        SupportPolygon::<f64>::hull(&nan).err(),
        Some(Error::NotFinite(Input::SupportPoint))
    );
}

proptest! {
    #[test]
    fn hull_contains_its_points_and_is_convex(pts in prop::collection::vec(prop::array::uniform2(-1.0..1.0f64), 3..=8), probe in prop::array::uniform2(-2.0..2.0f64)) {
        let pts: Vec<Vector2<f64>> = pts.into_iter().map(Vector2::from).collect();
        let Ok(hull) = SupportPolygon::<f64>::hull(&pts) else { return Ok(()) };
        let v = hull.vertices();
        for i in 0..v.len() {
            let (a, b, c) = (v[i], v[(i + 1) % v.len()], v[(i + 2) % v.len()]);
            prop_assert!((b - a).perp(&(c - b)) > 0.0, "counter-clockwise and strictly convex");
        }
        for p in &pts {
            prop_assert!(hull.signed_distance(p) <= 1e-12);
        }
        let probe = Vector2::from(probe);
        let d = hull.signed_distance(&probe);
        let planes = hull.half_planes();
        let worst = planes.iter().map(|h| h.normal.dot(&probe) - h.offset).fold(f64::MIN, f64::max);
        // The half-plane form agrees with the sign of the distance, and inside
        // the distance is the nearest edge's.
        prop_assert_eq!(d <= 0.0, worst <= 0.0);
        if d <= 0.0 {
            prop_assert!((d - worst).abs() < 1e-12);
        } else {
            prop_assert!(d >= worst - 1e-12);
        }
    }
}
