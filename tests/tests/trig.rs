//! Accuracy of `ergo_core::trig::SinCos`: against mpmath's correctly rounded
//! sine and cosine (`tests/data/trig/sincos.json`, written by
//! `tests/refgen/trig_ref.py`) at the hard arguments of the reduction, and
//! against the host libm on a dense grid over the reduced range, in f64 and
//! in f32 (libm's `sincosf` there); libm's answer outside the range and for
//! NaN and ±∞.

use ergo_core::trig::{REDUCED_RANGE, SinCos};
use ergo_tests::oracle::load;
use proptest::prelude::*;
use serde::Deserialize;

#[derive(Debug, Deserialize)]
struct Format<B> {
    /// `[x, sin x, cos x]` as IEEE bit patterns, sin and cos correctly rounded.
    points: Vec<[B; 3]>,
}

#[derive(Debug, Deserialize)]
struct File {
    f64: Format<u64>,
    f32: Format<u32>,
}

/// Distance in ulps between two finite numbers (±0 are the same number).
fn ulps64(a: f64, b: f64) -> u64 {
    let key = |x: f64| {
        let b = x.to_bits() as i64;
        if b < 0 { -(b & i64::MAX) } else { b }
    };
    key(a).abs_diff(key(b))
}

fn ulps32(a: f32, b: f32) -> u64 {
    let key = |x: f32| {
        let b = x.to_bits() as i32;
        if b < 0 { -(b & i32::MAX) } else { b }
    };
    u64::from(key(a).abs_diff(key(b)))
}

/// The worst (sin, cos) ulp errors over `xs` against `reference`.
fn worst64(xs: impl Iterator<Item = f64>, reference: impl Fn(f64) -> (f64, f64)) -> (u64, u64) {
    xs.fold((0, 0), |(ws, wc), x| {
        let ((s, c), (rs, rc)) = (x.sincos(), reference(x));
        (ws.max(ulps64(s, rs)), wc.max(ulps64(c, rc)))
    })
}

fn worst32(xs: impl Iterator<Item = f32>, reference: impl Fn(f32) -> (f32, f32)) -> (u64, u64) {
    xs.fold((0, 0), |(ws, wc), x| {
        let ((s, c), (rs, rc)) = (x.sincos(), reference(x));
        (ws.max(ulps32(s, rs)), wc.max(ulps32(c, rc)))
    })
}

fn grid(limit: f64, n: usize) -> impl Iterator<Item = f64> {
    (0..=n).map(move |i| -limit + 2.0 * limit * i as f64 / n as f64)
}

#[test]
fn within_one_ulp_of_the_correctly_rounded_values() {
    let file: File = load("trig/sincos.json");
    assert!(file.f64.points.len() > 4000 && file.f32.points.len() > 2000);
    let mut off = 0;
    for [x, s, c] in &file.f64.points {
        let (x, want) = (f64::from_bits(*x), (f64::from_bits(*s), f64::from_bits(*c)));
        let got = x.sincos();
        let e = (ulps64(got.0, want.0), ulps64(got.1, want.1));
        assert!(e.0 <= 1, "sin {x:e}: {} vs {}", got.0, want.0);
        assert!(e.1 <= 1, "cos {x:e}: {} vs {}", got.1, want.1);
        off += usize::from(e.0 > 0) + usize::from(e.1 > 0);
    }
    println!(
        "f64: {off} of {} values 1 ulp off",
        2 * file.f64.points.len()
    );
    let mut off = 0;
    for [x, s, c] in &file.f32.points {
        let (x, want) = (f32::from_bits(*x), (f32::from_bits(*s), f32::from_bits(*c)));
        let got = x.sincos();
        let e = (ulps32(got.0, want.0), ulps32(got.1, want.1));
        assert!(e.0 <= 1, "sin {x:e}: {} vs {}", got.0, want.0);
        assert!(e.1 <= 1, "cos {x:e}: {} vs {}", got.1, want.1);
        off += usize::from(e.0 > 0) + usize::from(e.1 > 0);
    }
    println!(
        "f32: {off} of {} values 1 ulp off",
        2 * file.f32.points.len()
    );
}

#[test]
fn within_one_ulp_of_libm_on_a_dense_grid() {
    // The joint range and beyond, densely (steps of 5e-6 rad), then the whole
    // reduced range. The host libm (glibc) is within about half an ulp.
    let near = grid(8.0, 3_200_000);
    let far = grid(REDUCED_RANGE, 2_000_001);
    let (s, c) = worst64(near.chain(far), |x| x.sin_cos());
    println!("f64: worst {s} ulp (sin), {c} ulp (cos) against libm");
    assert!(s <= 1 && c <= 1, "f64: {s} ulp (sin), {c} ulp (cos)");
    // f32 against the f64 libm rounded to f32: the correctly rounded value
    // but for double rounding.
    let xs = grid(16.0, 4_000_000).map(|x| x as f32);
    let (s, c) = worst32(xs, |x| {
        let (s, c) = f64::from(x).sin_cos();
        (s as f32, c as f32)
    });
    println!("f32: worst {s} ulp (sin), {c} ulp (cos) against libm in f64");
    assert!(s <= 1 && c <= 1, "f32: {s} ulp (sin), {c} ulp (cos)");
}

#[test]
fn every_f32_near_the_quadrant_boundaries() {
    // 20 000 consecutive f32 around each multiple of π/4 up to 5π.
    let mut xs = Vec::new();
    for k in -20..=20 {
        let centre = (f64::from(k) * core::f64::consts::FRAC_PI_4) as f32;
        let mut x = centre;
        for _ in 0..10_000 {
            x = x.next_down();
        }
        for _ in 0..20_000 {
            xs.push(x);
            x = x.next_up();
        }
    }
    let (s, c) = worst32(xs.into_iter(), |x| {
        let (s, c) = f64::from(x).sin_cos();
        (s as f32, c as f32)
    });
    assert!(s <= 1 && c <= 1, "f32: {s} ulp (sin), {c} ulp (cos)");
}

#[test]
fn libm_outside_the_reduced_range() {
    for x in [1024.5, -3.0e5, 1e22, f64::MAX, f64::MIN_POSITIVE.recip()] {
        assert_eq!(x.sincos(), (x.sin(), x.cos()), "{x}");
    }
    for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let (s, c) = x.sincos();
        assert!(s.is_nan() && c.is_nan(), "{x}");
    }
    for x in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let (s, c) = x.sincos();
        assert!(s.is_nan() && c.is_nan(), "{x}");
    }
}

proptest! {
    #[test]
    fn agrees_with_libm_anywhere(x in -2000.0..2000.0_f64) {
        let ((s, c), (ls, lc)) = (x.sincos(), x.sin_cos());
        prop_assert!(ulps64(s, ls) <= 1 && ulps64(c, lc) <= 1, "{x}");
        prop_assert!(s.abs() <= 1.0 && c.abs() <= 1.0);
    }

    #[test]
    fn agrees_with_libm_anywhere_f32(x in -40.0..40.0_f32) {
        let (s, c) = x.sincos();
        let (ls, lc) = f64::from(x).sin_cos();
        prop_assert!(ulps32(s, ls as f32) <= 1 && ulps32(c, lc as f32) <= 1, "{x}");
    }
}
