//! The solver's settings, their defaults per scalar and their validation.

use crate::{Real, real};

use super::QpError;

/// Solver settings; [`Settings::default`] picks values for the scalar.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings<T> {
    /// A constraint counts as satisfied when violated by at most this.
    pub primal_tolerance: T,
    /// A multiplier counts as having the right sign down to minus this.
    pub dual_tolerance: T,
    /// A new constraint is linearly dependent on the working set when its
    /// pivot is below this times its squared norm.
    pub pivot_tolerance: T,
    /// Cap on active-set iterations per solve (over all proximal steps).
    pub max_iterations: usize,
    /// Proximal weight ε, relative to the largest diagonal entry of `H`,
    /// used when `H` is only semidefinite.
    pub proximal_weight: T,
    /// Proximal iterations stop when a step moves x by at most this, relative.
    pub proximal_tolerance: T,
    /// Cap on proximal iterations.
    pub max_proximal_iterations: usize,
    /// Whether products with the rows of `A` visit only their non-zeros when
    /// that pays: `H` diagonal (so that `A R⁻¹` keeps `A`'s pattern) and at
    /// most a third of `A` non-zero. The results agree with the dense
    /// products to rounding.
    pub sparse_rows: bool,
}

impl<T: Real> Default for Settings<T> {
    /// f64: primal 1e-10, dual 1e-12, pivot 1e-12, proximal ε 1e-6 with
    /// step tolerance 1e-12. f32: 1e-5, 1e-6, 1e-6, ε 1e-3, 1e-6. Caps:
    /// 1000 iterations, 2000 proximal iterations.
    fn default() -> Self {
        let double = T::default_epsilon() < real(1e-10);
        let pick = |a: f64, b: f64| real::<T>(if double { a } else { b });
        Self {
            primal_tolerance: pick(1e-10, 1e-5),
            dual_tolerance: pick(1e-12, 1e-6),
            pivot_tolerance: pick(1e-12, 1e-6),
            max_iterations: 1000,
            proximal_weight: pick(1e-6, 1e-3),
            proximal_tolerance: pick(1e-12, 1e-6),
            max_proximal_iterations: 2000,
            sparse_rows: true,
        }
    }
}

impl<T: Real> Settings<T> {
    /// Checks that tolerances are finite and positive and caps non-zero.
    pub fn validate(&self) -> Result<(), QpError> {
        let checks = [
            (self.primal_tolerance, "primal_tolerance"),
            (self.dual_tolerance, "dual_tolerance"),
            (self.pivot_tolerance, "pivot_tolerance"),
            (self.proximal_weight, "proximal_weight"),
            (self.proximal_tolerance, "proximal_tolerance"),
        ];
        for (v, name) in checks {
            if !(v > T::zero() && v.is_finite()) {
                return Err(QpError::BadSetting(name));
            }
        }
        if self.max_iterations == 0 {
            return Err(QpError::BadSetting("max_iterations"));
        }
        if self.max_proximal_iterations == 0 {
            return Err(QpError::BadSetting("max_proximal_iterations"));
        }
        Ok(())
    }
}
