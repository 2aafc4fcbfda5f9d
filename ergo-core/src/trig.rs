//! Sine and cosine of one angle with one shared range reduction.
//!
//! Forward kinematics needs `sin q` and `cos q` of every joint angle; libm's
//! `sincos` is exact to within one ulp over every finite double, which costs
//! a general reduction and a call per joint. Joint angles are a few radians,
//! so in `f64` [`SinCos::sincos`] reduces by π/2 once, evaluates both
//! polynomials on the reduced argument, and hands arguments beyond
//! [`REDUCED_RANGE`] (and NaN and ±∞) to libm.
//!
//! `f32` keeps libm's `sincosf`. The same scheme in `f32` (P1, P2 with 19
//! bits, |k| < 16, three coefficients per polynomial) measured within 1 ulp
//! too, but the f32 whole-body posture optimisation is sensitive to the last
//! bit of every sine: from the cold start of its test it stalled at the first
//! iteration (as it also ends in another state with correctly rounded f32
//! values), so the f32 path stays bit-identical to before.
//!
//! **Reduction** (Cody and Waite 1980, *Software Manual for the Elementary
//! Functions*, ch. 8): `k = round(x · 2/π)` by adding and subtracting
//! `1.5 · 2^52`, then `r = x − k P1 − k P2 − k P3` with
//! `π/2 ≈ P1 + P2 + P3`, where P1 and P2 carry 42 significant bits and P3 is
//! rounded to 53. For `|k| < 2^10` (so `|x| ≤` [`REDUCED_RANGE`] = 1024 rad),
//! since 42 + 1 + 10 = 53: `k P1` and `k P2` are exact, `x − k P1` is exact
//! (Sterbenz), and the rounding error of `(x − k P1) − k P2` is recovered
//! exactly (Fast2Sum, or the difference is itself exact when
//! `|x − k P1| < |k P2|`). The reduced argument is kept as `r + lo`; its
//! absolute error is below `2^-128`, while no double in the range lies
//! closer than `2^-60.4` to a nonzero multiple of π/2 (at k = 29, enumerated
//! over every k by `tests/refgen/trig_ref.py`): the reduction's relative
//! error is below `2^-68`.
//!
//! **Polynomials** on `|r| ≤ π/4` (`z = r²`):
//! `sin(r + lo) ≈ r + r z S(z) + lo` and `cos(r + lo) ≈ 1 − z/2 + z² C(z) − r lo`,
//! where `S` and `C` are Chebyshev fits in `z` of `(sin r − r)/r³` and
//! `(cos r − 1 + z/2)/z²` (Cody and Waite's form; 6 coefficients each,
//! fitted with mpmath by `tests/refgen/trig_ref.py`), with relative errors
//! of `2^-55.5` (sin) and `2^-59.5` (cos). The rounding error of `1 − z/2`
//! is added back. The quadrant `k mod 4` then swaps and negates the pair.
//!
//! **Accuracy.** Measured in `tests/tests/trig.rs` against mpmath's
//! correctly rounded values at the hard arguments of the reduction
//! (`tests/data/trig/`) and against libm on a dense grid over
//! `[−REDUCED_RANGE, REDUCED_RANGE]`: at most 1 ulp from the correctly
//! rounded result (95 % of the reference values correctly rounded).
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

/// `|x|` (rad) up to which the `f64` [`SinCos::sincos`] reduces by itself;
/// beyond it, and for NaN and ±∞, it returns libm's `sincos`.
pub const REDUCED_RANGE: f64 = 1024.0;

/// 2/π rounded to `f64`.
const TWO_OVER_PI: f64 = core::f64::consts::FRAC_2_PI;
/// `1.5 · 2^52`: adding and subtracting it rounds to an integer.
const SHIFT: f64 = 6755399441055744.0;
/// `π/2 ≈ P1 + P2 + P3` (Cody–Waite split, see the module docs).
const PI_OVER_2: [f64; 3] = [
    1.5707963267950618,
    -1.6513995372428237e-13,
    1.6446256936324258e-26,
];
/// Coefficients of `S(z) ≈ (sin r − r) / r³` in `z = r²`, ascending.
const SIN: [f64; 6] = [
    -0.16666666666666666,
    0.008333333333330948,
    -0.0001984126983675854,
    2.7557316102534617e-6,
    -2.505113184128889e-8,
    1.5918129027234826e-10,
];
/// Coefficients of `C(z) ≈ (cos r − 1 + z/2) / z²`, ascending.
const COS: [f64; 6] = [
    0.041666666666666664,
    -0.0013888888888887398,
    2.4801587298765665e-5,
    -2.7557317271718644e-7,
    2.087614626607931e-9,
    -1.1382632258093615e-11,
];

/// The scalars of the kernels' joint sines and cosines: `f32` and `f64`.
pub trait SinCos: Sized {
    /// `(sin x, cos x)`. `f64`: within 1 ulp of the correctly rounded values
    /// for `|x| ≤` [`REDUCED_RANGE`] (see the module documentation), libm's
    /// result elsewhere, and `sin(−0)` may return `+0`. `f32`: libm's
    /// `sincosf`.
    fn sincos(self) -> (Self, Self);
}

impl SinCos for f64 {
    #[inline(always)]
    fn sincos(self) -> (Self, Self) {
        sin_cos(self)
    }
}

impl SinCos for f32 {
    #[inline]
    fn sincos(self) -> (Self, Self) {
        libm::sincosf(self)
    }
}

/// libm's `sincos`, for arguments outside the reduced range.
#[cold]
fn outside(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// `c[0] + z c[1] + z² c[2] + …` by Horner's rule.
#[inline(always)]
fn horner(c: &[f64], z: f64) -> f64 {
    c.iter()
        .rev()
        .copied()
        .reduce(|acc, c| acc * z + c)
        .unwrap_or(0.0)
}

/// The reduction and the two polynomials of the module documentation.
#[inline(always)]
fn sin_cos(x: f64) -> (f64, f64) {
    // Written so that NaN fails the test too.
    if !(x.abs() <= REDUCED_RANGE) {
        return outside(x);
    }
    let shifted = x * TWO_OVER_PI + SHIFT;
    let k = shifted - SHIFT;
    let [p1, p2, p3] = PI_OVER_2;
    let r1 = x - k * p1;
    let w = k * p2;
    let r = r1 - w;
    let lo = ((r1 - r) - w) - k * p3;
    let z = r * r;
    let sin = r + (r * z * horner(&SIN, z) + lo);
    let half = z * 0.5;
    let one_minus_half = 1.0 - half;
    let rounding = (1.0 - one_minus_half) - half;
    let cos = one_minus_half + (rounding + (z * z * horner(&COS, z) - r * lo));
    // The last significand bits of `shifted` hold k, so these are k mod 4.
    let quadrant = shifted.to_bits();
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
