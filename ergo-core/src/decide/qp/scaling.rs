//! Equilibration: the solver works on the scaled problem
//!
//! ```text
//! H̃ = c D H D,   f̃ = c D f,   Ã = E A D,   l̃ = D⁻¹ l,   b̃ = E b,   x = D x̃
//! ```
//!
//! with `D`, `E` positive diagonal and `c > 0` from the modified Ruiz
//! equilibration of the KKT matrix `[H Aᵀ; A 0]` (Ruiz, "A scaling algorithm
//! to equilibrate both rows and columns norms in matrices", RAL-TR-2001-034;
//! with the cost scaling of OSQP, Stellato et al., Math. Prog. Comp. 12,
//! 2020, §5.1): each pass divides every column and row of the scaled KKT
//! matrix by about the square root of its ∞-norm. Every factor is a power
//! of two, so scaling and unscaling are exact, and a problem whose column
//! and row norms are already within a factor of two of one keeps `D = E = I`. The multipliers of the
//! original problem are `λ_bound,i = λ̃_i / (c d_i)` and `λ_row,i = e_i λ̃_i / c`.

use nalgebra::{SMatrix, SVector};

use crate::{Real, real};

/// Largest change of a variable's or row's factor in one pass, as a power
/// of two (OSQP clamps the norms to [1e-4, 1e4]; 2^±16 lets one pass fix
/// a 1e10 spread).
const MAX_EXPONENT: i32 = 16;

/// `D`, `E` and `c`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Scaling<T, const N: usize, const M: usize> {
    /// The variables' factors, `x = D x̃`.
    pub(super) d: SVector<T, N>,
    /// The rows' factors.
    pub(super) e: SVector<T, M>,
    /// The cost's factor.
    pub(super) c: T,
}

impl<T: Real, const N: usize, const M: usize> Scaling<T, N, M> {
    /// No scaling.
    pub(super) fn identity() -> Self {
        Self {
            d: SVector::repeat(T::one()),
            e: SVector::repeat(T::one()),
            c: T::one(),
        }
    }

    /// The objective scaled to unit size, then up to `passes` Ruiz passes
    /// over `[c H Aᵀ; A 0]` (stopping when a pass
    /// changes nothing: every column and row norm then within a factor of two
    /// of one), then
    /// `c` from the scaled `H`'s mean column norm and `‖D f‖∞`. Returns the
    /// scaling and `H̃ = c D H D`.
    pub(super) fn equilibrate(
        h: &SMatrix<T, N, N>,
        a: &SMatrix<T, M, N>,
        f: &SVector<T, N>,
        passes: usize,
    ) -> (Self, SMatrix<T, N, N>) {
        let mut s = Self::identity();
        let (mut hs, mut rows) = (*h, *a);
        if passes > 0 {
            // The objective first brought to unit size, so that the passes,
            // which weigh H against A, see the same matrix whatever the
            // objective's units.
            s.c = reciprocal_power_of_two(largest_magnitude(h.as_slice()).max(f.amax()));
            hs *= s.c;
        }
        for _ in 0..passes {
            let mut row_norms = SVector::<T, M>::zeros();
            let mut delta = SVector::<T, N>::zeros();
            for j in 0..N {
                let mut norm = largest_magnitude(&hs.data.0[j]);
                for (r, &v) in row_norms.iter_mut().zip(&rows.data.0[j]) {
                    let v = v.abs();
                    norm = larger(norm, v);
                    *r = larger(*r, v);
                }
                delta[j] = inverse_sqrt(norm);
            }
            let epsilon = row_norms.map(inverse_sqrt);
            let one = |k: &T| *k == T::one();
            if delta.iter().all(one) && epsilon.iter().all(one) {
                break;
            }
            for j in 0..N {
                for (i, v) in hs.data.0[j].iter_mut().enumerate() {
                    *v *= delta[i] * delta[j];
                }
                for (i, v) in rows.data.0[j].iter_mut().enumerate() {
                    *v *= epsilon[i] * delta[j];
                }
            }
            s.d.component_mul_assign(&delta);
            s.e.component_mul_assign(&epsilon);
        }
        if passes > 0 {
            let mut mean = T::zero();
            for column in &hs.data.0 {
                mean += largest_magnitude(column);
            }
            mean /= real(N.max(1) as f64);
            let linear = f.component_mul(&s.d).amax() * s.c;
            let cost = reciprocal_power_of_two(mean.max(linear));
            hs *= cost;
            s.c *= cost;
        }
        (s, hs)
    }

    /// `Ã = E A D`.
    pub(super) fn rows(&self, a: &SMatrix<T, M, N>) -> SMatrix<T, M, N> {
        SMatrix::from_fn(|i, j| a[(i, j)] * (self.e[i] * self.d[j]))
    }

    /// `f̃ = c D f`.
    pub(super) fn linear(&self, f: &SVector<T, N>) -> SVector<T, N> {
        f.component_mul(&self.d) * self.c
    }

    /// `x = D x̃`.
    pub(super) fn unscale(&self, x: &SVector<T, N>) -> SVector<T, N> {
        x.component_mul(&self.d)
    }

    /// The scaled linear data: `f̃`, `D⁻¹ l`, `D⁻¹ u`, `E b_l`, `E b_u`.
    pub(super) fn linear_data(
        &self,
        f: &SVector<T, N>,
        bounds: (&SVector<T, N>, &SVector<T, N>),
        row_bounds: (&SVector<T, M>, &SVector<T, M>),
    ) -> Linear<T, N, M> {
        Linear {
            f: self.linear(f),
            lower: bounds.0.component_div(&self.d),
            upper: bounds.1.component_div(&self.d),
            row_lower: row_bounds.0.component_mul(&self.e),
            row_upper: row_bounds.1.component_mul(&self.e),
        }
    }
}

/// The linear data of the scaled problem, which the iterations read.
#[derive(Clone, Copy, Debug)]
pub(super) struct Linear<T, const N: usize, const M: usize> {
    pub(super) f: SVector<T, N>,
    pub(super) lower: SVector<T, N>,
    pub(super) upper: SVector<T, N>,
    pub(super) row_lower: SVector<T, M>,
    pub(super) row_upper: SVector<T, M>,
}

/// `‖v‖∞` of a column.
fn largest_magnitude<T: Real>(v: &[T]) -> T {
    v.iter().fold(T::zero(), |m, x| larger(m, x.abs()))
}

/// The larger of two finite values, as a comparison and a select (which
/// vectorises; `max`'s NaN rule does not, and the data are finite here).
fn larger<T: Real>(a: T, b: T) -> T {
    if b > a { b } else { a }
}

/// The binary exponent `e` of `v` (`2^e ≤ v < 2^(e+1)`) and whether its
/// mantissa is at least `√2` (so `log2 v` rounds to `e + 1`), for a
/// positive finite `v`; `None` otherwise. Read from the bits of `v` as an
/// f64 (exact for f32 and f64): no logarithm is taken.
fn exponent<T: Real>(v: T) -> Option<(i32, bool)> {
    let v: f64 = v.to_subset()?;
    (v > 0.0 && v.is_finite()).then(|| {
        let bits = v.to_bits();
        let exponent = ((bits >> 52) & 0x7ff) as i32 - 1023;
        let mantissa = f64::from_bits((bits & ((1 << 52) - 1)) | (1023 << 52));
        (exponent, mantissa >= core::f64::consts::SQRT_2)
    })
}

/// `2^k`, exactly, for `k` within `±limit` (and within f32's normal range).
fn power_of_two<T: Real>(k: i32, limit: i32) -> T {
    let k = k.clamp(-limit, limit).clamp(-126, 126);
    real(f64::from_bits(((k + 1023) as u64) << 52))
}

/// `2^−round(log2(v) / 2)`, about `1 / √v` (the scaled norm lands within
/// a factor of two of one): `−⌈e/2⌉` for the exponent `e` of `v`. One for
/// a zero (an empty column or row) or a non-finite `v`.
fn inverse_sqrt<T: Real>(v: T) -> T {
    exponent(v).map_or_else(T::one, |(e, _)| power_of_two(-((e + 1) >> 1), MAX_EXPONENT))
}

/// `2^−round(log2 v)` (so `c v` lands within a factor of `√2` of one),
/// unclamped but for the scalar's range, so that an objective times any
/// power of two gives the same scaled problem; one for a zero or
/// non-finite `v`.
fn reciprocal_power_of_two<T: Real>(v: T) -> T {
    exponent(v).map_or_else(T::one, |(e, up)| {
        power_of_two(-(e + i32::from(up)), i32::MAX)
    })
}
