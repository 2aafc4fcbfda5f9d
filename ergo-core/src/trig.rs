//! Sine and cosine of one angle with one shared range reduction.
//!
//! Forward kinematics needs `sin q` and `cos q` of every joint angle; libm's
//! `sincos` is exact to within one ulp over every finite double, which costs
//! a general reduction and a call per joint. Joint angles are a few radians,
//! so [`SinCos::sincos`] reduces by π/2 once, evaluates both polynomials on
//! the reduced argument, and hands arguments outside a small range (and NaN
//! and ±∞) to libm.
//!
//! **Reduction** (Cody and Waite 1980, *Software Manual for the Elementary
//! Functions*, ch. 8): `k = round(x · 2/π)` by adding and subtracting
//! `1.5 · 2^(p−1)` (p the significand bits), then
//! `r = x − k P1 − k P2 − k P3` with `π/2 ≈ P1 + P2 + P3`, where P1 and P2
//! carry `b` significant bits (42 for `f64`, 19 for `f32`) and P3 is rounded
//! to the format. For `|k| < 2^K` (K = 10 for `f64`, 4 for `f32`; so
//! `|x| ≤` [`SinCos::REDUCED_RANGE`], 1024 and 16 rad) with `b + 1 + K = p`:
//! `k P1` and `k P2` are exact, `x − k P1` is exact (Sterbenz), and the
//! rounding error of `(x − k P1) − k P2` is recovered exactly (Fast2Sum, or
//! the difference is itself exact when `|x − k P1| < |k P2|`). The reduced
//! argument is kept as `r + lo`; its absolute error is below `2^-128` (`f64`)
//! and `2^-59` (`f32`), while no format number in the range lies closer than
//! `2^-60.4` (`f64`, at k = 29) or `2^-26.3` (`f32`, at k = 3) to a nonzero
//! multiple of π/2 (enumerated over every k by `tests/refgen/trig_ref.py`):
//! the reduction's relative error is below `2^-68` and `2^-32`.
//!
//! **Polynomials** on `|r| ≤ π/4` (`z = r²`):
//! `sin(r + lo) ≈ r + r z S(z) + lo` and `cos(r + lo) ≈ 1 − z/2 + z² C(z) − r lo`,
//! where `S` and `C` are Chebyshev fits in `z` of `(sin r − r)/r³` and
//! `(cos r − 1 + z/2)/z²` (Cody and Waite's form; coefficients fitted with
//! mpmath by `tests/refgen/trig_ref.py`): 6 coefficients each for `f64`,
//! with relative errors of `2^-55.5` (sin) and `2^-59.5` (cos), 3 each for
//! `f32`, `2^-26.2` and `2^-30.2`. The rounding error of `1 − z/2` is added
//! back. The quadrant `k mod 4` then swaps and negates the pair.
//!
//! **Accuracy.** Measured in `tests/tests/trig.rs` against mpmath's
//! correctly rounded values (`tests/data/trig/`) and against libm on a dense
//! grid over `[−REDUCED_RANGE, REDUCED_RANGE]`: at most 1 ulp from the
//! correctly rounded result, in both formats.
//!
//! ```
//! use ergo_core::trig::SinCos;
//!
//! let (s, c) = 0.5_f64.sincos();
//! assert!((s - 0.5_f64.sin()).abs() <= f64::EPSILON * s);
//! assert!((c - 0.5_f64.cos()).abs() <= f64::EPSILON * c);
//! // Outside the reduced range, and for NaN, libm answers.
//! assert!(f64::NAN.sincos().0.is_nan());
//! assert_eq!(1e6_f64.sincos(), libm::sincos(1e6));
//! ```

use nalgebra::RealField;

/// The scalars with a one-reduction sine and cosine: `f32` and `f64`.
pub trait SinCos: Sized {
    /// `|x|` up to which [`SinCos::sincos`] reduces by itself (rad); beyond
    /// it, and for NaN and ±∞, it returns libm's `sincos`.
    const REDUCED_RANGE: Self;

    /// `(sin x, cos x)`, within 1 ulp of the correctly rounded values for
    /// `|x| ≤` [`SinCos::REDUCED_RANGE`] (see the module documentation);
    /// libm's result elsewhere. `sin(−0)` may return `+0`.
    fn sincos(self) -> (Self, Self);
}

impl SinCos for f64 {
    const REDUCED_RANGE: Self = 1024.0;

    #[inline(always)]
    fn sincos(self) -> (Self, Self) {
        sin_cos(self)
    }
}

impl SinCos for f32 {
    const REDUCED_RANGE: Self = 16.0;

    #[inline(always)]
    fn sincos(self) -> (Self, Self) {
        sin_cos(self)
    }
}

/// The constants of one floating-point format for [`sin_cos`].
trait Format: RealField + Copy + SinCos {
    /// 2/π rounded to the format.
    const TWO_OVER_PI: Self;
    /// `1.5 · 2^(p−1)`: adding and subtracting it rounds to an integer.
    const SHIFT: Self;
    /// `π/2 ≈ P1 + P2 + P3` (Cody–Waite split, see the module docs).
    const PI_OVER_2: [Self; 3];
    /// Coefficients of `S(z) ≈ (sin r − r) / r³` in `z = r²`, ascending.
    const SIN: &'static [Self];
    /// Coefficients of `C(z) ≈ (cos r − 1 + z/2) / z²`, ascending.
    const COS: &'static [Self];
    /// `k mod 4` from `x · 2/π + SHIFT`, whose last significand bits hold `k`.
    fn quadrant(shifted: Self) -> u32;
    /// libm's `sincos`, for arguments outside the reduced range.
    fn libm(self) -> (Self, Self);
}

impl Format for f64 {
    const TWO_OVER_PI: Self = core::f64::consts::FRAC_2_PI;
    const SHIFT: Self = 6755399441055744.0;
    const PI_OVER_2: [Self; 3] = [
        1.5707963267950618,
        -1.6513995372428237e-13,
        1.6446256936324258e-26,
    ];
    const SIN: &'static [Self] = &[
        -0.16666666666666666,
        0.008333333333330948,
        -0.0001984126983675854,
        2.7557316102534617e-6,
        -2.505113184128889e-8,
        1.5918129027234826e-10,
    ];
    const COS: &'static [Self] = &[
        0.041666666666666664,
        -0.0013888888888887398,
        2.4801587298765665e-5,
        -2.7557317271718644e-7,
        2.087614626607931e-9,
        -1.1382632258093615e-11,
    ];

    #[inline(always)]
    fn quadrant(shifted: Self) -> u32 {
        (shifted.to_bits() & 3) as u32
    }

    #[cold]
    fn libm(self) -> (Self, Self) {
        libm::sincos(self)
    }
}

impl Format for f32 {
    const TWO_OVER_PI: Self = core::f32::consts::FRAC_2_PI;
    const SHIFT: Self = 12582912.0;
    const PI_OVER_2: [Self; 3] = [1.570797, -6.397586e-7, 7.443548e-13];
    const SIN: &'static [Self] = &[-0.16666664, 0.008332748, -0.0001958789];
    const COS: &'static [Self] = &[0.041666664, -0.0013888302, 2.4547942e-5];

    #[inline(always)]
    fn quadrant(shifted: Self) -> u32 {
        shifted.to_bits() & 3
    }

    #[cold]
    fn libm(self) -> (Self, Self) {
        libm::sincosf(self)
    }
}

/// `c[0] + z c[1] + z² c[2] + …` by Horner's rule.
#[inline(always)]
fn horner<T: Format>(c: &[T], z: T) -> T {
    c.iter()
        .rev()
        .copied()
        .reduce(|acc, c| acc * z + c)
        .unwrap_or_else(T::zero)
}

/// The reduction and the two polynomials of the module documentation.
#[inline(always)]
fn sin_cos<T: Format>(x: T) -> (T, T) {
    // Written so that NaN fails the test too.
    if !(x.abs() <= T::REDUCED_RANGE) {
        return x.libm();
    }
    let shifted = x * T::TWO_OVER_PI + T::SHIFT;
    let k = shifted - T::SHIFT;
    let [p1, p2, p3] = T::PI_OVER_2;
    let r1 = x - k * p1;
    let w = k * p2;
    let r = r1 - w;
    let lo = ((r1 - r) - w) - k * p3;
    let z = r * r;
    let sin = r + (r * z * horner(T::SIN, z) + lo);
    let half = z * nalgebra::convert(0.5);
    let one_minus_half = T::one() - half;
    let rounding = (T::one() - one_minus_half) - half;
    let cos = one_minus_half + (rounding + (z * z * horner(T::COS, z) - r * lo));
    let quadrant = T::quadrant(shifted);
    let (sin, cos) = if quadrant & 1 == 0 {
        (sin, cos)
    } else {
        (cos, -sin)
    };
    if quadrant & 2 == 0 {
        (sin, cos)
    } else {
        (-sin, -cos)
    }
}
