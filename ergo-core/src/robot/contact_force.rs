//! The external wrench at the end effector and the "push to finish" gesture
//! (kim2019, "Robot Interaction Controller": the operator pushes the end
//! effector along the base y axis; the push is detected "by projecting the
//! estimated external torques to the robot end effector through the
//! pseudoinverse of the Jacobian transpose").
//!
//! **Wrench.** From `τ_ext = Jᵀ F` the least-squares wrench is
//! `F = (Jᵀ)⁺ τ_ext = (J Jᵀ)⁻¹ J τ_ext` for a Jacobian of full row rank. ergo
//! uses the damped form `F = (J Jᵀ + λ² I)⁻¹ J τ_ext` ([`external_wrench`]):
//! `λ = 0` is the exact pseudo-inverse; `λ > 0` bounds the wrench near
//! singular configurations at the price of a bias of order `λ²/σ²`.
//!
//! **Push detector.** [`PushDetector`] fires once when the force component
//! along an axis has exceeded a threshold continuously for a hold time. The
//! paper gives neither; ergo's defaults are [`PUSH_THRESHOLD`] = 15 N and
//! [`PUSH_DURATION`] = 0.3 s (its own choice): 15 N deflects the 1500 N/m
//! impedance of kim2019 by 1 cm, a deliberate push well above the few
//! newtons of error of a model-based external-torque estimate, yet far
//! below the 140 N quasi-static limit ISO/TS 15066 sets for the hands; the
//! 0.3 s hold rejects bumps and impacts (tens of milliseconds) while a push
//! still registers in a fraction of a second.
//!
//! # Example
//!
//! ```
//! use ergo_core::robot::contact_force::{PushDetector, external_wrench};
//! use nalgebra::{SMatrix, SVector};
//!
//! let j = SMatrix::<f64, 6, 7>::from_fn(|r, c| if r == c { 1.0 } else if c == 6 { 0.5 } else { 0.0 });
//! let push = SVector::<f64, 6>::from([0.0, 20.0, 0.0, 0.0, 0.0, 0.0]); // 20 N along y
//! let f = external_wrench(&j, &(j.transpose() * push), 0.0)?;
//! assert!((f - push).norm() < 1e-9);
//! let mut d = PushDetector::<f64>::default(); // +y, 15 N, 0.3 s, either sign
//! assert!(!d.update(0.0, &f));
//! assert!(d.update(0.3, &f)); // once ...
//! assert!(!d.update(0.4, &f)); // ... per push
//! # Ok::<(), ergo_core::Error>(())
//! ```

use nalgebra::{SMatrix, SVector, Vector3};

use crate::error::{Error, Input, finite_all, non_negative, positive};
use crate::math::Cholesky;
use crate::{Real, real};

/// Default push threshold (N), ergo's choice (see the module documentation).
pub const PUSH_THRESHOLD: f64 = 15.0;
/// Default hold time of a push (s), ergo's choice.
pub const PUSH_DURATION: f64 = 0.3;

/// The end-effector wrench `F = (J Jᵀ + λ² I)⁻¹ J τ_ext` explaining the
/// external joint torques `τ_ext = Jᵀ F` (kim2019; `damping` is `λ`, in the
/// units of `J`'s singular values; `λ = 0` is the exact pseudo-inverse of Jᵀ).
///
/// Errors: NaN → [`Error::NotFinite`]; negative `λ` →
/// [`Error::Negative`]; `J Jᵀ + λ² I` singular (a rank-deficient `J` with
/// `λ = 0`) → [`Error::Singular`]`(Input::Jacobian)`.
pub fn external_wrench<T: Real, const N: usize>(
    j: &SMatrix<T, 6, N>,
    tau_ext: &SVector<T, N>,
    damping: T,
) -> Result<SVector<T, 6>, Error> {
    finite_all(j, Input::Jacobian)?;
    for (i, &t) in tau_ext.iter().enumerate() {
        crate::error::finite(t, Input::Torque(i))?;
    }
    let lambda = non_negative(damping, Input::Control("wrench damping"))?;
    let a = j * j.transpose() + SMatrix::<T, 6, 6>::identity() * (lambda * lambda);
    let chol = Cholesky::nonsingular(&a).ok_or(Error::Singular(Input::Jacobian))?;
    Ok(chol.solve(&(j * tau_ext)))
}

/// Which sign of the force along the axis counts as a push.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PushSign {
    /// Only a force along `+axis`.
    Positive,
    /// Only a force along `−axis`.
    Negative,
    /// Either direction (kim2019 says only "in the y axis").
    Either,
}

/// Detects a sustained push along an axis (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PushDetector<T> {
    axis: Vector3<T>,
    threshold: T,
    duration: T,
    sign: PushSign,
    pushing_since: Option<T>,
    fired: bool,
}

impl<T: Real> Default for PushDetector<T> {
    /// +y of the robot base, [`PUSH_THRESHOLD`], [`PUSH_DURATION`], either sign.
    fn default() -> Self {
        Self {
            axis: Vector3::y(),
            threshold: real(PUSH_THRESHOLD),
            duration: real(PUSH_DURATION),
            sign: PushSign::Either,
            pushing_since: None,
            fired: false,
        }
    }
}

impl<T: Real> PushDetector<T> {
    /// A detector along `axis` (finite, non-zero; normalised here) with a
    /// threshold force (N, positive) and a hold time (s, not negative),
    /// counting either sign.
    pub fn new(axis: Vector3<T>, threshold: T, duration: T) -> Result<Self, Error> {
        finite_all(&axis, Input::TaskDirection)?;
        let norm = axis.norm();
        if !(norm > T::zero()) {
            return Err(Error::OutOfRange(Input::TaskDirection));
        }
        Ok(Self {
            axis: axis / norm,
            threshold: positive(threshold, Input::Control("push threshold"))?,
            duration: non_negative(duration, Input::Duration)?,
            ..Self::default()
        })
    }

    /// The same detector counting only the given sign.
    pub fn with_sign(self, sign: PushSign) -> Self {
        Self { sign, ..self }
    }

    /// Forgets any push in progress.
    pub fn reset(&mut self) {
        self.pushing_since = None;
        self.fired = false;
    }

    /// Feeds the wrench (fx fy fz mx my mz) at time `t` (s); `true` exactly
    /// once per push, on the first cycle at which the force along the axis
    /// has exceeded the threshold for `duration`. The force must drop below
    /// the threshold before the next push can fire. A non-finite time or
    /// wrench counts as no push; a time earlier than the push's start
    /// restarts its timer.
    pub fn update(&mut self, t: T, wrench: &SVector<T, 6>) -> bool {
        let f = self.axis.dot(&wrench.fixed_rows::<3>(0));
        let pushing = t.is_finite()
            && f.is_finite()
            && match self.sign {
                PushSign::Positive => f >= self.threshold,
                PushSign::Negative => -f >= self.threshold,
                PushSign::Either => f.abs() >= self.threshold,
            };
        if !pushing {
            self.reset();
            return false;
        }
        let since = match self.pushing_since {
            Some(s) if s <= t => s,
            _ => t,
        };
        self.pushing_since = Some(since);
        if !self.fired && t - since >= self.duration {
            self.fired = true;
            return true;
        }
        false
    }
}
