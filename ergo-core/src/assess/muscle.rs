//! A ten-muscle Hill arm and its muscular manipulability (kim2021 eq. 16-19).
//!
//! The arm has the four joints of [`crate::body::presets::arm`]: shoulder flexion,
//! abduction, internal rotation and elbow flexion. Each muscle `i` has a
//! moment arm `r_ij(q_j)` about each joint `j` (positive: the muscle drives
//! the joint's positive direction), so that the joint torques of muscle
//! forces `F_m` are `τ = J_mᵀ F_m` with the muscle Jacobian `J_m = [r_ij]`
//! (10×4). Muscle forces follow a Hill model at zero velocity (eq. 17):
//! `F_m = F_hill α`, `F_hill = diag(F0_i f_L(l̃_i) cos φ_i)`, with activation
//! `0 ≤ α ≤ 1` and the active force–length curve `f_L(l̃) = exp(−(l̃ − 1)²/γ)`
//! (Thelen 2003, γ = 0.5 as in OpenSim's arm26). The endpoint force of the
//! activations is `F = J⁺ᵀ J_mᵀ F_hill α` (eq. 16), whose ellipsoid for
//! `‖α‖ ≤ 1` is `K = (J⁺ᵀ J_mᵀ F_hill)(J⁺ᵀ J_mᵀ F_hill)ᵀ` (eq. 18), with
//! `J⁺ᵀ = (J Jᵀ)⁻¹ J` for the positional 3×4 arm Jacobian `J`. The capacity
//! ratio is `M = λ_min(K) / λ_max(K)`; [`crate::assess::workspace`] normalises it by
//! the workspace maximum (eq. 19).
//!
//! # The muscles and their data
//!
//! kim2021 lists "clavicular and sternal part of Deltoid, Pectoralis major,
//! Biceps short head and Triceps long head, Biceps long head, Triceps
//! lateral and medial head, Brachioradialis and Brachialis". The deltoid has
//! no sternal part; ergo takes the deltoid's clavicular (anterior, DELT1) and
//! acromial (middle, DELT2) parts and the sternal part of pectoralis major
//! (PECM2), so that every shoulder direction has a driver.
//!
//! All numbers come from one generic model, MoBL-ARMS v4.1 (Saul et al.
//! 2014, `MOBL_ARMS_41.osim`), whose architecture is Holzbaur et al. 2005's
//! with rescaled F0: F0, optimal fibre length and pennation are read from the
//! model file; moment arms are `−dL/dq` by central finite differences in
//! OpenSim 4.6 with the shoulder-girdle couplings re-assembled
//! (`tests/refgen/mobl_moment_arms.py` prints the table below). They agree
//! with the MyoArm (MuJoCo) values of `shared/reference/biomech.md` §3.2
//! except where MuJoCo's wrapping differs (DELT2 and TRIlong).
//! Abduction is MoBL's elevation in the frontal plane, flexion its elevation
//! in the sagittal plane, rotation its humeral axial rotation; treating them
//! as the separate joints of the ergo arm, each moment arm a function of its
//! own joint's angle only, is ergo's approximation. Each moment arm is the
//! least-squares quadratic through its samples (fitted at construction),
//! which stays within 4 mm of every sample (BRD's worst); outside the sampled ranges
//! (flexion and abduction 0–90°, rotation ±45°, elbow 0–120°) it
//! extrapolates. Every field is public and can be overridden.
//!
//! Fibre lengths: with rigid tendons `Δl_fibre = Δl_mt / cos φ`, and
//! `Δl_mt = −Σ_j ∫ r_ij dq_j`. ergo places every fibre at its optimal length
//! at the centre of the sampled ranges (flexion 45°, abduction 45°, rotation
//! 0°, elbow 60°); musculotendon lengths are not in the reference data, so
//! this is a modelling choice, overridable as [`ArmMuscles::reference`].

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use crate::Real;
use crate::body::Side;
use crate::body::kinematics::{Jacobian, Kinematics};
use crate::error::{Error, Input, finite, finite_all, non_negative, positive};
use crate::math::{LeastSquares, RankSettings, left_svd};
use crate::real;

/// Number of muscles.
pub const MUSCLES: usize = 10;
/// Number of arm joints: shoulder flexion, abduction, rotation, elbow.
pub const ARM_JOINTS: usize = 4;

/// A moment arm as a quadratic in its joint angle: `r(q) = c0 + c1 q + c2 q²`
/// (m, rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MomentArm<T> {
    /// Coefficients `c0, c1, c2`.
    pub coefficients: [T; 3],
}

impl<T: Real> MomentArm<T> {
    /// The zero moment arm of a joint the muscle does not cross.
    pub fn zero() -> Self {
        Self {
            coefficients: [T::zero(); 3],
        }
    }

    /// The least-squares quadratic through samples `(angle in degrees,
    /// moment arm in mm)`; needs three distinct angles.
    pub fn fit(samples: &[(f64, f64)]) -> Result<Self, Error> {
        let mut ls = LeastSquares::<T, 3>::new();
        for (k, &(deg, mm)) in samples.iter().enumerate() {
            let q: T = real(deg.to_radians());
            finite(q, Input::Muscle("moment arm samples", k))?;
            ls.add_row(
                &SVector::from([T::one(), q, q * q]),
                finite(real(mm / 1000.0), Input::Muscle("moment arm samples", k))?,
            );
        }
        let x = ls.solve(&RankSettings::default())?.x;
        Ok(Self {
            coefficients: [x[0], x[1], x[2]],
        })
    }

    /// `r(q)`.
    pub fn at(&self, q: T) -> T {
        let [c0, c1, c2] = self.coefficients;
        c0 + q * (c1 + q * c2)
    }

    /// `∫_a^b r(q) dq`.
    pub fn integral(&self, a: T, b: T) -> T {
        let [c0, c1, c2] = self.coefficients;
        let f = |q: T| q * (c0 + q * (c1 / real(2.0) + q * c2 / real(3.0)));
        f(b) - f(a)
    }
}

/// One muscle of the arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Muscle<T> {
    /// Name (OpenSim's).
    pub name: &'static str,
    /// Maximum isometric force F0 (N).
    pub max_force: T,
    /// Optimal fibre length (m).
    pub optimal_length: T,
    /// Pennation angle at optimal length (rad).
    pub pennation: T,
    /// Moment arms about flexion, abduction, rotation, elbow.
    pub moment_arms: [MomentArm<T>; ARM_JOINTS],
}

/// The ten-muscle arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmMuscles<T> {
    /// The muscles, in kim2021's order: DELT1, DELT2, PECM2, BICshort,
    /// TRIlong, BIClong, TRIlat, TRImed, BRD, BRA.
    pub muscles: [Muscle<T>; MUSCLES],
    /// Joint angles at which every fibre is at its optimal length.
    pub reference: SVector<T, ARM_JOINTS>,
    /// Width γ of the active force–length curve.
    pub width: T,
}

/// Samples (degrees, mm) of one muscle's moment arm about each joint.
pub type Samples = [&'static [(f64, f64)]; ARM_JOINTS];

/// One row of [`MOBL`]: name, F0 (N), optimal fibre length (m), pennation
/// (degrees), moment-arm samples about flexion, abduction, rotation, elbow.
pub type MuscleRow = (&'static str, f64, f64, f64, Samples);

const FLEXION: [f64; 4] = [0.0, 30.0, 60.0, 90.0];
const ABDUCTION: [f64; 4] = [0.0, 30.0, 60.0, 90.0];
const ROTATION: [f64; 3] = [-45.0, 0.0, 45.0];
const ELBOW: [f64; 5] = [0.0, 30.0, 60.0, 90.0, 120.0];

macro_rules! samples {
    ($angles:expr, [$($v:expr),*]) => {{
        const A: &[f64] = &$angles;
        const V: &[f64] = &[$($v),*];
        const S: [(f64, f64); V.len()] = {
            let mut s = [(0.0, 0.0); V.len()];
            let mut i = 0;
            while i < V.len() {
                s[i] = (A[i], V[i]);
                i += 1;
            }
            s
        };
        &S
    }};
}

/// The ten muscles' data from MoBL-ARMS v4.1 (see the module documentation),
/// as [`ArmMuscles::mobl`] reads them.
pub const MOBL: [MuscleRow; MUSCLES] = [
    (
        "DELT1",
        1218.9,
        0.0976,
        22.0,
        [
            samples!(FLEXION, [37.7, 43.7, 42.0, 25.2]),
            samples!(ABDUCTION, [-12.6, -5.3, 8.0, 22.9]),
            samples!(ROTATION, [18.2, 4.5, -1.9]),
            &[],
        ],
    ),
    (
        "DELT2",
        1103.5,
        0.1078,
        15.0,
        [
            samples!(FLEXION, [1.1, 13.1, 19.0, 21.0]),
            samples!(ABDUCTION, [23.6, 29.9, 28.6, 27.6]),
            samples!(ROTATION, [2.9, 1.4, -2.1]),
            &[],
        ],
    ),
    (
        "PECM2",
        658.3,
        0.1385,
        26.0,
        [
            samples!(FLEXION, [23.5, -2.9, -34.5, -54.6]),
            samples!(ABDUCTION, [-42.9, -35.2, -26.2, -19.1]),
            samples!(ROTATION, [15.3, 9.6, -5.6]),
            &[],
        ],
    ),
    (
        "BICshort",
        316.8,
        0.1321,
        0.0,
        [
            samples!(FLEXION, [13.8, -7.3, -25.6, -32.5]),
            samples!(ABDUCTION, [-30.7, -36.3, -32.0, -23.2]),
            samples!(ROTATION, [7.0, 4.2, -1.9]),
            samples!(ELBOW, [11.2, 23.3, 37.2, 45.8, 44.1]),
        ],
    ),
    (
        "TRIlong",
        771.8,
        0.134,
        12.0,
        [
            samples!(FLEXION, [-15.9, -20.9, -23.4, -23.6]),
            samples!(ABDUCTION, [-6.9, -8.8, -13.3, -17.6]),
            samples!(ROTATION, [3.0, -4.9, -9.4]),
            samples!(ELBOW, [-20.1, -24.1, -21.2, -19.6, -19.2]),
        ],
    ),
    (
        "BIClong",
        525.1,
        0.1157,
        0.0,
        [
            samples!(FLEXION, [7.6, 6.7, 7.2, 8.9]),
            samples!(ABDUCTION, [5.2, 0.2, -4.0, -6.2]),
            samples!(ROTATION, [-3.9, 5.3, 13.5]),
            samples!(ELBOW, [11.2, 23.3, 37.2, 45.8, 44.1]),
        ],
    ),
    (
        "TRIlat",
        717.5,
        0.1138,
        9.0,
        [
            &[],
            &[],
            &[],
            samples!(ELBOW, [-20.1, -24.1, -21.2, -19.6, -19.2]),
        ],
    ),
    (
        "TRImed",
        717.5,
        0.1138,
        9.0,
        [
            &[],
            &[],
            &[],
            samples!(ELBOW, [-20.1, -24.1, -21.2, -19.6, -19.2]),
        ],
    ),
    (
        "BRD",
        276.0,
        0.1726,
        0.0,
        [
            &[],
            &[],
            &[],
            samples!(ELBOW, [13.2, 31.8, 57.9, 78.6, 89.7]),
        ],
    ),
    (
        "BRA",
        1177.37,
        0.0858,
        0.0,
        [
            &[],
            &[],
            &[],
            samples!(ELBOW, [10.0, 12.3, 16.7, 22.7, 23.5]),
        ],
    ),
];

impl<T: Real> ArmMuscles<T> {
    /// The MoBL-ARMS arm described in the module documentation.
    pub fn mobl() -> Result<Self, Error> {
        let mut muscles = [Muscle {
            name: "",
            max_force: T::zero(),
            optimal_length: T::zero(),
            pennation: T::zero(),
            moment_arms: [MomentArm::zero(); ARM_JOINTS],
        }; MUSCLES];
        for (m, (name, f0, l_opt, pennation, samples)) in muscles.iter_mut().zip(MOBL) {
            let mut arms = [MomentArm::zero(); ARM_JOINTS];
            for (arm, s) in arms.iter_mut().zip(samples) {
                if !s.is_empty() {
                    *arm = MomentArm::fit(s)?;
                }
            }
            *m = Muscle {
                name,
                max_force: real(f0),
                optimal_length: real(l_opt),
                pennation: real(pennation.to_radians()),
                moment_arms: arms,
            };
        }
        Ok(Self {
            muscles,
            reference: SVector::from([45.0f64, 45.0, 0.0, 60.0].map(|d| real::<T>(d.to_radians()))),
            width: real(0.5),
        })
    }

    /// Checks every parameter: finite, F0 ≥ 0, optimal length > 0,
    /// 0 ≤ pennation < 90°, γ > 0.
    pub fn validate(&self) -> Result<(), Error> {
        for (i, m) in self.muscles.iter().enumerate() {
            non_negative(m.max_force, Input::Muscle("max_force", i))?;
            positive(m.optimal_length, Input::Muscle("optimal_length", i))?;
            non_negative(m.pennation, Input::Muscle("pennation", i))?;
            if !(m.pennation < real(core::f64::consts::FRAC_PI_2)) {
                return Err(Error::OutOfRange(Input::Muscle("pennation", i)));
            }
            for a in &m.moment_arms {
                for c in a.coefficients {
                    finite(c, Input::Muscle("moment_arms", i))?;
                }
            }
        }
        finite_all(&self.reference, Input::Muscle("reference", 0))?;
        positive(self.width, Input::Muscle("width", 0))?;
        Ok(())
    }

    /// The muscle Jacobian `J_m` (10×4): `r_ij(q_j)` (m).
    pub fn moment_arms(&self, q: &SVector<T, ARM_JOINTS>) -> SMatrix<T, MUSCLES, ARM_JOINTS> {
        SMatrix::from_fn(|i, j| self.muscles[i].moment_arms[j].at(q[j]))
    }

    /// Normalised fibre lengths `l̃ = 1 + Δl_mt / (l_opt cos φ)`, with
    /// `Δl_mt = −Σ_j ∫_{q_ref,j}^{q_j} r_ij`.
    pub fn fibre_lengths(&self, q: &SVector<T, ARM_JOINTS>) -> SVector<T, MUSCLES> {
        SVector::from_fn(|i, _| {
            let m = &self.muscles[i];
            let dl = (0..ARM_JOINTS).fold(T::zero(), |s, j| {
                s - m.moment_arms[j].integral(self.reference[j], q[j])
            });
            T::one() + dl / (m.optimal_length * m.pennation.cos())
        })
    }

    /// The diagonal of `F_hill`: `F0 f_L(l̃) cos φ` (N).
    pub fn hill(&self, q: &SVector<T, ARM_JOINTS>) -> SVector<T, MUSCLES> {
        let l = self.fibre_lengths(q);
        SVector::from_fn(|i, _| {
            let m = &self.muscles[i];
            let d = l[i] - T::one();
            m.max_force * (-(d * d) / self.width).exp() * m.pennation.cos()
        })
    }

    /// Muscle forces `F_m = F_hill α` (eq. 17) for activations `0 ≤ α ≤ 1`.
    pub fn forces(
        &self,
        q: &SVector<T, ARM_JOINTS>,
        activation: &SVector<T, MUSCLES>,
    ) -> Result<SVector<T, MUSCLES>, Error> {
        for (i, a) in activation.iter().enumerate() {
            finite(*a, Input::Activation(i))?;
            if *a < T::zero() || *a > T::one() {
                return Err(Error::OutOfRange(Input::Activation(i)));
            }
        }
        Ok(self.hill(q).component_mul(activation))
    }
}

/// The muscular manipulability ellipsoid of one posture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MuscularManipulability<T> {
    /// `K` of eq. 18 (N²).
    pub k: Matrix3<T>,
    /// Eigenvalues of `K`, descending (N²): the squared semi-axes of the
    /// endpoint-force ellipsoid.
    pub eigenvalues: Vector3<T>,
    /// Eigenvectors of `K` (columns, world axes), in the order of the eigenvalues.
    pub eigenvectors: Matrix3<T>,
}

impl<T: Real> MuscularManipulability<T> {
    /// The capacity ratio `M = λ_min / λ_max` of kim2021 (1 for a sphere).
    pub fn ratio(&self) -> T {
        self.eigenvalues[2] / self.eigenvalues[0]
    }

    /// `M̃ = M / M_max` for the workspace maximum `max` of a
    /// [`scan`](crate::assess::workspace::scan) (kim2021 eq. 19 constrains
    /// `M̃ ≥ M̃_th`, 80 % in the paper).
    pub fn normalized(&self, max: T) -> T {
        self.ratio() / max
    }
}

/// Cap on the Jacobi sweeps of the SVDs.
const MAX_SWEEPS: usize = 40;

/// A Jacobian whose smallest singular value is below this fraction of its
/// largest counts as singular.
pub const SINGULAR_TOLERANCE: f64 = 1e-6;

/// kim2021 eq. 16-18 for the arm whose joints are `joints` (flexion,
/// abduction, rotation, elbow) in `kin`'s model and whose hand is on `side`.
///
/// Fails with [`Error::Singular`] when the arm's positional Jacobian loses
/// rank (e.g. a straight elbow): `J⁺` is then undefined.
pub fn muscular_manipulability<T: Real, const N: usize>(
    kin: &Kinematics<'_, T, N>,
    side: Side,
    joints: [usize; ARM_JOINTS],
    muscles: &ArmMuscles<T>,
) -> Result<MuscularManipulability<T>, Error> {
    muscles.validate()?;
    manipulability_of_valid(kin, side, joints, muscles)
}

/// [`muscular_manipulability`] for `muscles` already validated: the
/// optimiser checks the table once per solve, not per evaluation.
pub(crate) fn manipulability_of_valid<T: Real, const N: usize>(
    kin: &Kinematics<'_, T, N>,
    side: Side,
    joints: [usize; ARM_JOINTS],
    muscles: &ArmMuscles<T>,
) -> Result<MuscularManipulability<T>, Error> {
    let mut full = Jacobian::zeros();
    kin.hand_jacobian(side, &mut full)?;
    let mut q = SVector::<T, ARM_JOINTS>::zeros();
    let mut j = SMatrix::<T, 3, ARM_JOINTS>::zeros();
    for (c, &joint) in joints.iter().enumerate() {
        if joint >= N {
            return Err(Error::OutOfRange(Input::JointAngle(joint)));
        }
        q[c] = kin.q()[joint];
        j.set_column(c, &full.joints.fixed_view::<3, 1>(0, joint));
    }
    let svd = left_svd(&j, MAX_SWEEPS)?;
    if !(svd.sigma[2] > real::<T>(SINGULAR_TOLERANCE) * svd.sigma[0]) {
        return Err(Error::Singular(Input::Jacobian));
    }
    // J⁺ᵀ = (J Jᵀ)⁻¹ J = U Σ⁻² Uᵀ J.
    let inv =
        svd.u * Matrix3::from_diagonal(&svd.sigma.map(|s| T::one() / (s * s))) * svd.u.transpose();
    let pinv_t = inv * j;
    let a =
        pinv_t * muscles.moment_arms(&q).transpose() * SMatrix::from_diagonal(&muscles.hill(&q));
    let e = left_svd(&a, MAX_SWEEPS)?;
    Ok(MuscularManipulability {
        k: a * a.transpose(),
        eigenvalues: e.sigma.map(|s| s * s),
        eigenvectors: e.u,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadratic_fits_stay_within_4_mm_of_the_samples() {
        let arm = ArmMuscles::<f64>::mobl().expect("muscles");
        for (m, (_, _, _, _, samples)) in arm.muscles.iter().zip(MOBL) {
            for (j, s) in samples.iter().enumerate() {
                for &(deg, mm) in s.iter() {
                    let r = m.moment_arms[j].at(deg.to_radians()) * 1000.0;
                    assert!(
                        (r - mm).abs() < 4.0,
                        "{} joint {j} at {deg}°: {r} vs {mm} mm",
                        m.name
                    );
                }
            }
        }
    }

    #[test]
    fn moment_arms_are_minus_the_length_gradient() {
        let arm = ArmMuscles::<f64>::mobl().expect("muscles");
        let q = SVector::from([0.4, 0.7, -0.2, 1.1]);
        let r = arm.moment_arms(&q);
        for j in 0..ARM_JOINTS {
            let h = 1e-6;
            let (mut a, mut b) = (q, q);
            a[j] += h;
            b[j] -= h;
            let (la, lb) = (arm.fibre_lengths(&a), arm.fibre_lengths(&b));
            for i in 0..MUSCLES {
                let m = &arm.muscles[i];
                let scale = m.optimal_length * m.pennation.cos();
                let dl = (la[i] - lb[i]) / (2.0 * h) * scale;
                assert!((dl + r[(i, j)]).abs() < 1e-8, "{} joint {j}", m.name);
            }
        }
    }
}
