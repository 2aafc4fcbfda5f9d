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
//! matrix by the square root of its ∞-norm. Every factor is a power of two,
//! so scaling and unscaling are exact, and a problem whose norms are already
//! within a factor of two of one keeps `D = E = I`. The multipliers of the
//! original problem are `λ_bound,i = λ̃_i / (c d_i)` and `λ_row,i = e_i λ̃_i / c`.

use nalgebra::{SMatrix, SVector};

use crate::{Real, real};

/// Largest change of a factor in one pass, as a power of two (OSQP clamps
/// the norms to [1e-4, 1e4]; 2^±16 lets one pass fix a 1e10 spread).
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

    /// Up to `passes` Ruiz passes over `[H Aᵀ; A 0]` (stopping when a pass
    /// changes nothing), then `c` from the scaled `H`'s mean column norm and
    /// `‖D f‖∞`.
    pub(super) fn equilibrate(
        h: &SMatrix<T, N, N>,
        a: &SMatrix<T, M, N>,
        f: &SVector<T, N>,
        passes: usize,
    ) -> Self {
        let mut s = Self::identity();
        for _ in 0..passes {
            let mut columns = SVector::<T, N>::zeros();
            let mut rows = SVector::<T, M>::zeros();
            for j in 0..N {
                for i in 0..N {
                    let v = (h[(i, j)] * s.d[i] * s.d[j]).abs();
                    columns[j] = columns[j].max(v);
                }
                for i in 0..M {
                    let v = (a[(i, j)] * s.e[i] * s.d[j]).abs();
                    columns[j] = columns[j].max(v);
                    rows[i] = rows[i].max(v);
                }
            }
            let mut changed = false;
            for j in 0..N {
                let k = inverse_sqrt(columns[j]);
                changed |= k != T::one();
                s.d[j] *= k;
            }
            for i in 0..M {
                let k = inverse_sqrt(rows[i]);
                changed |= k != T::one();
                s.e[i] *= k;
            }
            if !changed {
                break;
            }
        }
        if passes > 0 {
            let mut mean = T::zero();
            for j in 0..N {
                let column =
                    (0..N).fold(T::zero(), |m, i| m.max((h[(i, j)] * s.d[i] * s.d[j]).abs()));
                mean += column;
            }
            mean /= real(N.max(1) as f64);
            let linear = f.component_mul(&s.d).amax();
            s.c = power_of_two(T::one() / mean.max(linear));
        }
        s
    }

    /// `H̃ = c D H D`.
    pub(super) fn hessian(&self, h: &SMatrix<T, N, N>) -> SMatrix<T, N, N> {
        SMatrix::from_fn(|i, j| h[(i, j)] * (self.d[i] * self.d[j] * self.c))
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

/// `1 / √v` rounded to a power of two, within `2^±MAX_EXPONENT`; one for
/// a zero (an empty column or row) or non-finite `v`.
fn inverse_sqrt<T: Real>(v: T) -> T {
    if v > T::zero() && v.is_finite() {
        power_of_two(T::one() / v.sqrt())
    } else {
        T::one()
    }
}

/// The power of two nearest `v` in the logarithm, within
/// `2^±MAX_EXPONENT`; one for a zero or non-finite `v`.
fn power_of_two<T: Real>(v: T) -> T {
    if !(v > T::zero() && v.is_finite()) {
        return T::one();
    }
    let exponent: f64 = v.log2().round().to_subset().unwrap_or(0.0);
    let exponent = (exponent as i32).clamp(-MAX_EXPONENT, MAX_EXPONENT);
    real::<T>(2.0).powi(exponent)
}
