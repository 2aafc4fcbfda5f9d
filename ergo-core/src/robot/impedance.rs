//! Cartesian impedance control of a redundant torque-controlled arm
//! (kim2019 eq. 8-10, after Albu-Schäffer et al. 2003, ref. 30).
//!
//! The commanded joint torques of the arm are the interaction part of the
//! external torques of kim2019 eq. 8, `τ_ext = Jᵀ F_c + τ_st`:
//!
//! - the Cartesian impedance wrench, kim2019 eq. 9,
//!   `F = K (X_d − X_a) + D (Ẋ_d − Ẋ_a)` with `Ẋ_a = J q̇`, where the pose
//!   error `X_d − X_a` is [`pose_error`] (position difference and the
//!   rotation vector of `R_d R_aᵀ`, both in base axes);
//! - the damping by double diagonalisation, kim2019 eq. 10
//!   `D = 2 Q D_ξ K_d0^½ Qᵀ` with `K = Q K_d0 Qᵀ` and `Λ = Q Qᵀ`
//!   (`reference/biomech.md` §8): solve the generalised eigenproblem
//!   `K v = w Λ v` with `Vᵀ Λ V = I`, set `Q = V⁻ᵀ`, and
//!   `D = Q diag(2ζ√wᵢ) Qᵀ` ([`damping_matrix`]), against the Cartesian
//!   inertia `Λ = (J M⁻¹ Jᵀ)⁻¹` ([`cartesian_inertia`]);
//! - a null-space posture task `τ_st = N (K_n (q_null − q) − D_n q̇)`.
//!
//! **Null-space projection.** kim2019 names a "stiffness-consistent
//! projection \[31\]" (Dietrich, Ott, Albu-Schäffer 2015, not in `papers/`)
//! without giving its weighting. That overview writes the projectors of a
//! task torque as `N = I − Jᵀ J^{W+ᵀ}` with the weighted pseudo-inverse
//! `J^{W+} = W⁻¹ Jᵀ (J W⁻¹ Jᵀ)⁻¹`; ergo uses the weighting `W = M`, the
//! dynamically consistent projector `N = I − Jᵀ J̄ᵀ` with
//! `J̄ = M⁻¹ Jᵀ Λ`. It is the one under which the null-space torque causes
//! no end-effector acceleration: `J M⁻¹ τ_st = 0` exactly, so the posture
//! task never disturbs the Cartesian impedance.
//!
//! **Null-space damping.** The null stiffness `K_n = k_n I` (N·m/rad on every
//! joint, kim2019: 100 N·m/rad) is damped by the same double diagonalisation
//! against the joint inertia: `D_n = damping_matrix(k_n I, M, ζ_n)`, so each
//! joint-space mode of `M q̈ = −K_n q` gets the damping ratio `ζ_n`.
//!
//! Gravity and Coriolis compensation (the `g` and `C q̇` of eq. 8) are not
//! part of these torques: the LBR's controller adds them.
//!
//! # Example
//!
//! ```
//! use ergo_core::robot::impedance::{Impedance, ImpedanceGains, ImpedanceInput};
//! use nalgebra::{Isometry3, SMatrix, SVector, Vector3};
//!
//! // A 7-DoF arm whose first six joints move the end effector directly.
//! let j = SMatrix::<f64, 6, 7>::from_fn(|r, c| if r == c { 1.0 } else if c == 6 { 0.1 } else { 0.0 });
//! let m = SMatrix::<f64, 7, 7>::identity() * 2.0;
//! let actual = Isometry3::identity();
//! let desired = Isometry3::translation(0.01, 0.0, 0.0); // 1 cm ahead along x
//! let (zero6, zero7) = (SVector::zeros(), SVector::zeros());
//! let imp = Impedance::<f64, 7>::new(ImpedanceGains::default())?;
//! let out = imp.torques(&ImpedanceInput {
//!     jacobian: &j, mass_matrix: &m, actual: &actual, desired: &desired,
//!     desired_twist: &zero6, q: &zero7, qd: &zero7, q_null: &zero7,
//! })?;
//! // At rest the wrench is the stiffness times the error: 1500 N/m × 1 cm.
//! assert!((out.wrench[0] - 15.0).abs() < 1e-9);
//! # Ok::<(), ergo_core::Error>(())
//! ```

use nalgebra::{Isometry3, SMatrix, SVector};

use crate::error::{Error, Input, finite_all, positive};
use crate::math::{Cholesky, left_svd};
use crate::{Real, real};

/// Cap on the Jacobi sweeps of the symmetric eigenproblem in
/// [`double_diagonalisation`] (a 7×7 converges in under 10).
const MAX_SWEEPS: usize = 60;

/// Gains of the Cartesian impedance and of the null-space posture task.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpedanceGains<T> {
    /// Translational stiffness on x, y and z (N/m); kim2019: 1500 N/m.
    pub translational: T,
    /// Rotational stiffness about x, y and z (N·m/rad); kim2019: 150 N·m/rad.
    pub rotational: T,
    /// Damping ratio ζ of every Cartesian mode (kim2019 eq. 10: ξᵢ = 0.7).
    pub damping_ratio: T,
    /// Joint stiffness of the null-space posture task (N·m/rad); kim2019:
    /// 100 N·m/rad.
    pub null_stiffness: T,
    /// Damping ratio of the null-space modes (the double diagonalisation of
    /// `k_n I` against `M`); 0.7 like the Cartesian modes (ergo's choice,
    /// kim2019 gives no null-space damping).
    pub null_damping_ratio: T,
}

impl<T: Real> Default for ImpedanceGains<T> {
    /// The gains of kim2019 ("Robot Interaction Controller"): 1500 N/m,
    /// 150 N·m/rad, ζ = 0.7, null space 100 N·m/rad with ζ_n = 0.7.
    fn default() -> Self {
        Self {
            translational: real(1500.0),
            rotational: real(150.0),
            damping_ratio: real(0.7),
            null_stiffness: real(100.0),
            null_damping_ratio: real(0.7),
        }
    }
}

impl<T: Real> ImpedanceGains<T> {
    /// Checks that every gain is finite and strictly positive.
    pub fn validate(&self) -> Result<(), Error> {
        positive(
            self.translational,
            Input::Control("translational stiffness"),
        )?;
        positive(self.rotational, Input::Control("rotational stiffness"))?;
        positive(self.damping_ratio, Input::Control("damping ratio"))?;
        positive(self.null_stiffness, Input::Control("null stiffness"))?;
        positive(
            self.null_damping_ratio,
            Input::Control("null damping ratio"),
        )?;
        Ok(())
    }

    /// The Cartesian stiffness `K = diag(k_t, k_t, k_t, k_r, k_r, k_r)`.
    pub fn stiffness(&self) -> SMatrix<T, 6, 6> {
        let (t, r) = (self.translational, self.rotational);
        SMatrix::from_diagonal(&SVector::<T, 6>::from([t, t, t, r, r, r]))
    }
}

/// The Cartesian inertia of the end effector and the factor it came from.
struct TaskInertia<T, const N: usize> {
    /// Cholesky factor of the joint mass matrix `M`.
    mass_factor: Cholesky<T, N>,
    /// `Λ = (J M⁻¹ Jᵀ)⁻¹`.
    lambda: SMatrix<T, 6, 6>,
}

fn task_inertia<T: Real, const N: usize>(
    j: &SMatrix<T, 6, N>,
    m: &SMatrix<T, N, N>,
) -> Result<TaskInertia<T, N>, Error> {
    finite_all(j, Input::Jacobian)?;
    finite_all(m, Input::Control("mass matrix"))?;
    let mass_factor =
        Cholesky::nonsingular(m).ok_or(Error::NotPositive(Input::Control("mass matrix")))?;
    // J M⁻¹ Jᵀ = Xᵀ X with X = L⁻¹ Jᵀ.
    let x = mass_factor.forward(&j.transpose());
    let inverse_lambda = x.transpose() * x;
    let l = Cholesky::nonsingular(&inverse_lambda).ok_or(Error::Singular(Input::Jacobian))?;
    Ok(TaskInertia {
        mass_factor,
        lambda: l.inverse(),
    })
}

/// The Cartesian inertia `Λ = (J M⁻¹ Jᵀ)⁻¹` of the end effector
/// (Albu-Schäffer et al. 2003, used in kim2019 eq. 10).
///
/// `M` must be symmetric positive definite (its lower triangle is read),
/// else [`Error::NotPositive`]; a Jacobian without full row rank gives
/// [`Error::Singular`]`(Input::Jacobian)`; NaN gives [`Error::NotFinite`].
pub fn cartesian_inertia<T: Real, const N: usize>(
    j: &SMatrix<T, 6, N>,
    m: &SMatrix<T, N, N>,
) -> Result<SMatrix<T, 6, 6>, Error> {
    Ok(task_inertia(j, m)?.lambda)
}

/// The simultaneous diagonalisation of a stiffness `K` and an inertia `Λ`
/// (biomech.md §8): `Λ = Q Qᵀ`, `K = Q diag(w) Qᵀ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DoubleDiagonalisation<T, const D: usize> {
    /// `Q = V⁻ᵀ`, where the columns of `V` are the generalised eigenvectors
    /// of `K v = w Λ v` normalised to `Vᵀ Λ V = I`.
    pub q: SMatrix<T, D, D>,
    /// The generalised eigenvalues `w` (squared natural frequencies,
    /// 1/s²), descending.
    pub w: SVector<T, D>,
}

/// Solves `K v = w Λ v` for symmetric positive-definite `K` and `Λ`.
///
/// With `Λ = L Lᵀ` (Cholesky) and the symmetric eigendecomposition
/// `L⁻¹ K L⁻ᵀ = U diag(w) Uᵀ`, `V = L⁻ᵀ U` and `Q = V⁻ᵀ = L U`. The
/// eigendecomposition is a one-sided Jacobi SVD (the matrix is positive
/// definite, so its singular values are its eigenvalues), capped at 60 sweeps
/// ([`Error::NotConverged`]). The symmetric part of `K` is used.
///
/// Errors: NaN → [`Error::NotFinite`]; `K` or `Λ` not positive definite →
/// [`Error::NotPositive`] (`Input::Control("stiffness")` /
/// `Input::Control("inertia")`).
pub fn double_diagonalisation<T: Real, const D: usize>(
    k: &SMatrix<T, D, D>,
    lambda: &SMatrix<T, D, D>,
) -> Result<DoubleDiagonalisation<T, D>, Error> {
    finite_all(k, Input::Control("stiffness"))?;
    finite_all(lambda, Input::Control("inertia"))?;
    let k = (k + k.transpose()) * real::<T>(0.5);
    Cholesky::nonsingular(&k).ok_or(Error::NotPositive(Input::Control("stiffness")))?;
    let l = Cholesky::nonsingular(lambda).ok_or(Error::NotPositive(Input::Control("inertia")))?;
    // A = L⁻¹ K L⁻ᵀ = L⁻¹ (L⁻¹ K)ᵀ, symmetrised against rounding.
    let a = l.forward(&l.forward(&k).transpose());
    let a = (a + a.transpose()) * real::<T>(0.5);
    let svd = left_svd(&a, MAX_SWEEPS)?;
    Ok(DoubleDiagonalisation {
        q: l.l() * svd.u,
        w: svd.sigma,
    })
}

/// The damping matrix of kim2019 eq. 10 by double diagonalisation
/// (Albu-Schäffer et al. 2003; biomech.md §8): `D = Q diag(2ζ√wᵢ) Qᵀ` with
/// `Q`, `w` from [`double_diagonalisation`] of `K` against `Λ`.
///
/// Every mode of `Λ ẍ + D ẋ + K x = 0` then has the damping ratio `ζ`
/// (ζ = 1: critically damped). For one degree of freedom
/// `D = 2ζ√(kΛ)`. `ζ` must be finite and positive.
pub fn damping_matrix<T: Real, const D: usize>(
    k: &SMatrix<T, D, D>,
    lambda: &SMatrix<T, D, D>,
    zeta: T,
) -> Result<SMatrix<T, D, D>, Error> {
    let zeta = positive(zeta, Input::Control("damping ratio"))?;
    let dd = double_diagonalisation(k, lambda)?;
    let two_zeta = zeta + zeta;
    let scaled = SMatrix::<T, D, D>::from_fn(|r, c| dd.q[(r, c)] * two_zeta * dd.w[c].sqrt());
    Ok(scaled * dd.q.transpose())
}

/// The pose error `X_d − X_a` of kim2019 eq. 9 in the robot base frame:
/// `(p_d − p_a, r)` where `r` is the rotation vector (axis × angle, angle in
/// [0, π]) of `R_d R_aᵀ`, the rotation that takes the actual orientation to
/// the desired one, in base axes.
pub fn pose_error<T: Real>(desired: &Isometry3<T>, actual: &Isometry3<T>) -> SVector<T, 6> {
    let dp = desired.translation.vector - actual.translation.vector;
    let r = (desired.rotation * actual.rotation.inverse()).scaled_axis();
    SVector::<T, 6>::from([dp.x, dp.y, dp.z, r.x, r.y, r.z])
}

/// One control cycle's measurements and references.
#[derive(Clone, Copy, Debug)]
pub struct ImpedanceInput<'a, T, const N: usize> {
    /// Geometric Jacobian `J` (rows vx vy vz ωx ωy ωz, base axes).
    pub jacobian: &'a SMatrix<T, 6, N>,
    /// Joint mass matrix `M` (symmetric positive definite).
    pub mass_matrix: &'a SMatrix<T, N, N>,
    /// Measured end-effector pose `X_a` in the base frame.
    pub actual: &'a Isometry3<T>,
    /// Desired pose `X_d` in the base frame.
    pub desired: &'a Isometry3<T>,
    /// Desired twist `Ẋ_d` (v, ω in base axes).
    pub desired_twist: &'a SVector<T, 6>,
    /// Joint angles `q` (rad).
    pub q: &'a SVector<T, N>,
    /// Joint velocities `q̇` (rad/s).
    pub qd: &'a SVector<T, N>,
    /// Rest posture of the null-space task (rad).
    pub q_null: &'a SVector<T, N>,
}

/// The torques of one cycle and their parts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpedanceOutput<T, const N: usize> {
    /// Commanded joint torques `τ = Jᵀ F + τ_null` (N·m).
    pub torque: SVector<T, N>,
    /// The impedance wrench `F` of eq. 9 (N, N·m; base axes).
    pub wrench: SVector<T, 6>,
    /// The projected null-space torque `τ_null` (N·m).
    pub null_torque: SVector<T, N>,
    /// The damping matrix `D` of eq. 10 used this cycle.
    pub damping: SMatrix<T, 6, 6>,
}

/// The Cartesian impedance controller of kim2019 eq. 8-10 for an
/// `N`-joint arm (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impedance<T, const N: usize> {
    gains: ImpedanceGains<T>,
    stiffness: SMatrix<T, 6, 6>,
    null_stiffness: SMatrix<T, N, N>,
}

/// Checks a pose: finite, with a unit quaternion (to √ε).
fn check_pose<T: Real>(x: &Isometry3<T>, what: Input) -> Result<(), Error> {
    finite_all(&x.translation.vector, what)?;
    finite_all(&x.rotation.coords, what)?;
    if (x.rotation.coords.norm_squared() - T::one()).abs() > T::default_epsilon().sqrt() {
        return Err(Error::OutOfRange(what));
    }
    Ok(())
}

impl<T: Real, const N: usize> Impedance<T, N> {
    /// A controller with validated gains.
    pub fn new(gains: ImpedanceGains<T>) -> Result<Self, Error> {
        gains.validate()?;
        Ok(Self {
            gains,
            stiffness: gains.stiffness(),
            null_stiffness: SMatrix::<T, N, N>::identity() * gains.null_stiffness,
        })
    }

    /// The gains.
    pub fn gains(&self) -> &ImpedanceGains<T> {
        &self.gains
    }

    /// The joint torques of one cycle, kim2019 eq. 8-10.
    ///
    /// Errors: any non-finite input → [`Error::NotFinite`]; a non-unit
    /// quaternion → [`Error::OutOfRange`]; `M` not positive definite →
    /// [`Error::NotPositive`]; `J` rank-deficient →
    /// [`Error::Singular`]`(Input::Jacobian)`.
    pub fn torques(
        &self,
        input: &ImpedanceInput<'_, T, N>,
    ) -> Result<ImpedanceOutput<T, N>, Error> {
        check_pose(input.actual, Input::Control("actual pose"))?;
        check_pose(input.desired, Input::Control("desired pose"))?;
        finite_all(input.desired_twist, Input::Control("desired twist"))?;
        finite_all(input.q, Input::Control("q"))?;
        finite_all(input.qd, Input::Control("qd"))?;
        finite_all(input.q_null, Input::Control("q_null"))?;
        let j = input.jacobian;
        let inertia = task_inertia(j, input.mass_matrix)?;
        let damping = damping_matrix(&self.stiffness, &inertia.lambda, self.gains.damping_ratio)?;
        let error = pose_error(input.desired, input.actual);
        let wrench = self.stiffness * error + damping * (input.desired_twist - j * input.qd);

        let null_damping = damping_matrix(
            &self.null_stiffness,
            input.mass_matrix,
            self.gains.null_damping_ratio,
        )?;
        let posture = self.null_stiffness * (input.q_null - input.q) - null_damping * input.qd;
        // N τ0 = τ0 − Jᵀ Λ J M⁻¹ τ0 (dynamically consistent, J̄ = M⁻¹ Jᵀ Λ).
        let task = j * inertia.mass_factor.solve(&posture);
        let null_torque = posture - j.transpose() * (inertia.lambda * task);
        Ok(ImpedanceOutput {
            torque: j.transpose() * wrench + null_torque,
            wrench,
            null_torque,
            damping,
        })
    }
}
