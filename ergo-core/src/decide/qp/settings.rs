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
    /// Proximal iterations stop when the stationarity residual a step leaves
    /// on the original problem, `ε ‖x_{k+1} − x_k‖∞`, is at most this times
    /// `1 + max(‖H x‖∞, ‖f‖∞)`.
    pub proximal_tolerance: T,
    /// The certificate behind [`Status::Solved`](super::Status::Solved): the
    /// primal residual, the stationarity residual and the complementarity
    /// of the returned point, each at most this absolute plus this relative
    /// to the norms of the terms it is made of (see
    /// [`Info`](super::Info)); also the relative tolerance of the
    /// unboundedness certificate.
    pub certificate_tolerance: T,
    /// Cap on proximal iterations.
    pub max_proximal_iterations: usize,
    /// Passes of the Ruiz equilibration of `[H Aᵀ; A 0]` when `H` and `A`
    /// are set (fewer when a pass changes nothing; 0 turns it off). The
    /// scaling is kept by the updates of `f`, the bounds and `A`.
    pub equilibration_passes: usize,
    /// Whether products with the rows of `A` visit only their non-zeros when
    /// that pays: `H` diagonal (so that `A R⁻¹` keeps `A`'s pattern) and at
    /// most a third of `A` non-zero. The results agree with the dense
    /// products to rounding.
    pub sparse_rows: bool,
}

impl<T: Real> Default for Settings<T> {
    /// f64: primal 1e-10, dual 1e-12, pivot 1e-12, proximal ε 1e-6 with
    /// tolerance 1e-12, certificate 1e-9 (qpbenchmark's high accuracy).
    /// f32: 1e-5, 1e-6, 1e-6, ε 1e-3, 1e-6, certificate 1e-3 (the f32
    /// posture optimisation's subproblems end with relative residuals
    /// between 1e-4 and 1e-3). Caps: 1000 iterations, 2000 proximal
    /// iterations; 10 equilibration passes.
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
            certificate_tolerance: pick(1e-9, 1e-3),
            max_proximal_iterations: 2000,
            equilibration_passes: 10,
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
            (self.certificate_tolerance, "certificate_tolerance"),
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
