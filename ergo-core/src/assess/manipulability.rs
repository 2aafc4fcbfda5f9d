//! Manipulability: the scalar index and the velocity and force ellipsoids
//! (Yoshikawa 1985; peternel2021 eq. 10-12; kim2021 footnote 3).
//!
//! From the SVD `J = U Σ Wᵀ` of an R×N Jacobian (R = 3 positional, 6 full):
//! - scalar manipulability `w = √det(J Jᵀ) = Π σ_i` (eq. 10), zero at a
//!   singular posture and never NaN;
//! - the velocity ellipsoid `{J q̇ : ‖q̇‖ ≤ 1}` has semi-axes `σ_i u_i`, the
//!   eigen-decomposition of `J Jᵀ = U Σ² Uᵀ` (eq. 11);
//! - the force ellipsoid `{f : ‖Jᵀ f‖ ≤ 1}` has semi-axes `u_i / σ_i`, the
//!   eigen-decomposition of `(J Jᵀ)⁻¹` (eq. 12): reciprocal along every axis;
//! - the radius along a unit task direction `d`:
//!   velocity `(dᵀ (J Jᵀ)⁻¹ d)^(−1/2) = (Σ (d·u_i)² / σ_i²)^(−1/2)`,
//!   force `(dᵀ J Jᵀ d)^(−1/2) = (Σ σ_i² (d·u_i)²)^(−1/2)`. At a singular
//!   posture the velocity radius is 0 and the force radius +∞ along the lost
//!   direction (the rank is decided with numpy's tolerance `max(R, N) ε
//!   σ_max`, and a direction within `√ε` of the moving plane lies in it);
//!   both stay finite and exact elsewhere.
//!
//! ```
//! use ergo_core::assess::manipulability::Manipulability;
//! use nalgebra::{Matrix3x4, Vector3};
//!
//! let j = Matrix3x4::new(0.3, 0.0, 0.0, 0.1, 0.0, 0.4, 0.0, 0.0, 0.0, 0.0, 0.2, 0.0);
//! let m = Manipulability::<f64, 3>::of(&j)?;
//! assert!((m.scalar() - (0.3f64.powi(2) + 0.1f64.powi(2)).sqrt() * 0.4 * 0.2).abs() < 1e-12);
//! let d = Vector3::y();
//! assert!((m.velocity_radius(&d)? - 0.4).abs() < 1e-12);
//! assert!((m.force_radius(&d)? - 2.5).abs() < 1e-12);
//! # Ok::<(), ergo_core::Error>(())
//! ```

use nalgebra::{SMatrix, SVector};

use crate::error::{Error, Input, finite_all};
use crate::math::{LeftSvd, left_svd};
use crate::{Real, real};

/// Cap on the Jacobi sweeps of the SVD (it converges in under 10 for 6×7).
pub const MAX_SWEEPS: usize = 40;

/// The manipulability of one Jacobian: its singular values and left singular vectors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Manipulability<T, const R: usize> {
    svd: LeftSvd<T, R>,
}

impl<T: Real, const R: usize> Manipulability<T, R> {
    /// The SVD of `j` (any R×N Jacobian; entries so large that the
    /// decomposition overflows are [`Error::OutOfRange`]), its rank decided: singular values
    /// at or below `max(R, N) ε σ_max` (numpy's `matrix_rank` tolerance: the
    /// rounding of the decomposition) are set to zero, so that a singular
    /// posture's lost direction is exactly lost rather than carried by a
    /// rounding-level σ (1e-17 for a straight elbow).
    pub fn of<const N: usize>(j: &SMatrix<T, R, N>) -> Result<Self, Error> {
        finite_all(j, Input::Jacobian)?;
        let mut svd = left_svd(j, MAX_SWEEPS)?;
        // Finite entries whose squares overflow (1e160 in f64) give infinite
        // singular values: refused rather than returned.
        if !svd.sigma.iter().chain(svd.u.iter()).all(|v| v.is_finite()) {
            return Err(Error::OutOfRange(Input::Jacobian));
        }
        let largest = svd.sigma.iter().fold(T::zero(), |m, s| m.max(*s));
        let tolerance = T::default_epsilon() * real(R.max(N) as f64) * largest;
        for s in svd.sigma.iter_mut() {
            if *s <= tolerance {
                *s = T::zero();
            }
        }
        Ok(Self { svd })
    }

    /// Scalar manipulability `w = √det(J Jᵀ)`, the product of the singular values.
    pub fn scalar(&self) -> T {
        self.svd.sigma.iter().fold(T::one(), |w, s| w * *s)
    }

    /// Singular values σ, descending: the velocity ellipsoid's semi-axis lengths.
    pub fn singular_values(&self) -> &SVector<T, R> {
        &self.svd.sigma
    }

    /// The ellipsoids' axis directions `u_i` (columns, in the order of
    /// [`singular_values`](Self::singular_values)); shared by both ellipsoids.
    pub fn axes(&self) -> &SMatrix<T, R, R> {
        &self.svd.u
    }

    /// Semi-axis lengths of the force ellipsoid, `1 / σ_i` (+∞ for σ_i = 0),
    /// along the same axes.
    pub fn force_semi_axes(&self) -> SVector<T, R> {
        // σ ≥ 0, so 1 / 0 is +∞.
        self.svd.sigma.map(|s| T::one() / s)
    }

    /// Radius of the velocity ellipsoid along the direction `d` (normalised):
    /// `(dᵀ (J Jᵀ)⁺ d)^(−1/2)` over the directions the arm can move in, zero
    /// when `d` leaves them. At a singular posture the ellipsoid is flat: a
    /// `d` within `√ε` of its plane (the rounding of `d` itself, built from
    /// `J`) lies in it and gets the flat ellipse's radius; one farther out
    /// has radius 0.
    pub fn velocity_radius(&self, d: &SVector<T, R>) -> Result<T, Error> {
        let d = unit(d)?;
        let off_range = T::default_epsilon().sqrt();
        let mut sum = T::zero();
        for i in 0..R {
            let p = self.svd.u.column(i).dot(&d);
            let s = self.svd.sigma[i];
            if s > T::zero() {
                sum += (p / s) * (p / s);
            } else if p.abs() > off_range {
                return Ok(T::zero());
            }
        }
        Ok(T::one() / sum.sqrt())
    }

    /// Radius of the force ellipsoid along the direction `d` (normalised);
    /// +∞ where the arm can resist any force (a singular direction).
    pub fn force_radius(&self, d: &SVector<T, R>) -> Result<T, Error> {
        let d = unit(d)?;
        let mut sum = T::zero();
        for i in 0..R {
            let p = self.svd.u.column(i).dot(&d) * self.svd.sigma[i];
            sum += p * p;
        }
        Ok(T::one() / sum.sqrt())
    }
}

fn unit<T: Real, const R: usize>(d: &SVector<T, R>) -> Result<SVector<T, R>, Error> {
    finite_all(d, Input::TaskDirection)?;
    let n = d.norm();
    if !(n > T::zero()) {
        return Err(Error::NotPositive(Input::TaskDirection));
    }
    Ok(d / n)
}
