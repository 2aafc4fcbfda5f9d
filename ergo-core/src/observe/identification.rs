//! Identification of the SESC parameters from calibration poses (kim2021
//! eq. 3).
//!
//! In a static pose the centre of pressure measured by a force plate is the
//! ground projection of the CoM, so each pose gives two equations of eq. 2,
//! `C_P − x0 = [B(q) Φ]_{x,y}`. Stacking p poses gives `W Φ = Ω` (W is 2p
//! rows); `Φ̂ = W⁺ Ω` is its least-squares solution.
//!
//! Which components of Φ are unknown is a [`Selection`] of `P` entries: a
//! planar model moved only in its plane cannot reveal the lateral
//! components, and links whose φ is structurally zero (the massless links
//! between the axes of a multi-DoF joint) need not be identified. The other
//! components keep their prior values (from [`Sesc::from_model`]) and are
//! moved to the right-hand side.
//!
//! Poses are added one at a time into a streaming QR factorisation
//! ([`LeastSquares`]), so memory is O(P²) whatever the number of poses.
//! [`select_poses`] picks a well-conditioned subset from a larger recording
//! (the paper chose p = 21 of 140).
//!
//! ```
//! use ergo_core::observe::identification::{Selection, SescIdentification};
//! use ergo_core::body::kinematics::{Kinematics, Posture};
//! use ergo_core::math::RankSettings;
//! use ergo_core::body::Side;
//! use ergo_core::body::presets::sagittal;
//! use ergo_core::observe::sesc::Sesc;
//! use nalgebra::{SVector, UnitQuaternion, Vector3};
//! # let a = ergo_core::body::anthropometry::Anthropometry::<f64>::de_leva(ergo_core::body::anthropometry::Sex::Male, 75.0, 1.8)?;
//! let model = sagittal::model(&a, Side::Right)?;
//! // The planar model moves in x–z: identify the x and z components (12 of them).
//! let selection = Selection::<12>::structural(&model, [true, false, true])?;
//! let mut id = SescIdentification::new(selection, Sesc::from_model(&model))?;
//! for k in 0..21 {
//!     let s = k as f64;
//!     let q = SVector::from([0.3 * s.sin(), 0.6 * (1.3 * s).cos(), 0.2 * (0.7 * s).sin(), 1.5 * (0.4 * s).sin(), 1.2 * (0.9 * s).cos().abs()]);
//!     let posture = Posture {
//!         position: Vector3::new(0.0, 0.0, 0.95),
//!         orientation: UnitQuaternion::from_euler_angles(0.0, 0.3 * (0.5 * s).sin(), 0.0),
//!         q,
//!     };
//!     let kin = Kinematics::compute(&model, &posture)?;
//!     let measured_cop = kin.com().xy(); // a force plate under a static pose
//!     id.add_pose(&kin, &measured_cop)?;
//! }
//! let identified = id.solve(&RankSettings::default())?;
//! assert_eq!(identified.rank, 12);
//! assert!(identified.rms_residual < 1e-12);
//! # Ok::<(), ergo_core::Error>(())
//! ```

use nalgebra::{SMatrix, SVector, Vector2, Vector3};

use crate::Real;
use crate::body::kinematics::Kinematics;
use crate::body::model::{BodyModel, LinkId};
use crate::error::{Error, Input, finite_all};
use crate::math::{Cholesky, LeastSquares, RankSettings};
use crate::observe::sesc::Sesc;

/// One identified component of Φ: a link and an axis of its frame (0, 1, 2 = x, y, z).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Component {
    /// The link.
    pub link: LinkId,
    /// The axis of the link frame.
    pub axis: usize,
}

/// The `P` components of Φ to identify.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Selection<const P: usize> {
    components: [Component; P],
}

impl<const P: usize> Selection<P> {
    /// The components on the axes marked in `axes` (x, y, z) of every link
    /// whose prior φ is not zero, except those W cannot tell apart: when a
    /// single revolute joint about coordinate axis `a` joins two such links,
    /// `R_child e_a = R_parent e_a` in every posture, so only the sum of their
    /// `a` components is identifiable; the parent's is identified and the
    /// child's keeps its prior value (the CoM is the same for every posture).
    ///
    /// Fails with [`Error::ParameterCount`] unless that makes exactly `P`
    /// components.
    pub fn structural<T: Real, const N: usize>(
        model: &BodyModel<T, N>,
        axes: [bool; 3],
    ) -> Result<Self, Error> {
        let prior = Sesc::from_model(model);
        let nonzero = |link| {
            prior
                .vector(link)
                .is_some_and(|v: &Vector3<T>| v.iter().any(|x| *x != T::zero()))
        };
        // The coordinate axis of joint `i`, if its parent's φ is not zero.
        let shared_axis = |i: usize| {
            let joint = &model.joints()[i];
            let on_axis = |a: usize| (0..3).all(|b| b == a || joint.axis[b] == T::zero());
            (0..3)
                .find(|&a| on_axis(a))
                .filter(|_| nonzero(joint.parent))
        };
        let links = core::iter::once(LinkId::Base).chain((0..N).map(LinkId::Joint));
        let mut components = [Component {
            link: LinkId::Base,
            axis: 0,
        }; P];
        let mut count = 0;
        for link in links {
            let merged = match link {
                LinkId::Joint(i) => shared_axis(i),
                LinkId::Base => None,
            };
            let keep = |a: &usize| axes[*a] && nonzero(link) && merged != Some(*a);
            for axis in (0..3).filter(keep) {
                if let Some(slot) = components.get_mut(count) {
                    *slot = Component { link, axis };
                }
                count += 1;
            }
        }
        if count != P {
            return Err(Error::ParameterCount {
                selected: count,
                capacity: P,
            });
        }
        Ok(Self { components })
    }

    /// The components, in the order of the identified vector.
    pub fn components(&self) -> &[Component; P] {
        &self.components
    }
}

/// The two regressor rows and measurements of one pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseRows<T, const P: usize> {
    /// Rows of W for the x and y equations.
    pub rows: [SVector<T, P>; 2],
    /// Right-hand sides Ω (measured CoP minus x0 minus the fixed components).
    pub omega: [T; 2],
}

/// The result of an identification.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Identified<T, const N: usize> {
    /// Φ̂: the prior with the selected components replaced.
    pub sesc: Sesc<T, N>,
    /// Numerical rank of W (the number of selected parameters).
    pub rank: usize,
    /// Condition number of W.
    pub condition: T,
    /// Root-mean-square CoP residual over all equations (m).
    pub rms_residual: T,
    /// Number of poses used.
    pub poses: usize,
}

/// Streaming identification of `P` SESC components of an `N`-joint model.
#[derive(Clone, Copy, Debug)]
pub struct SescIdentification<T, const N: usize, const P: usize> {
    selection: Selection<P>,
    prior: Sesc<T, N>,
    ls: LeastSquares<T, P>,
}

impl<T: Real, const N: usize, const P: usize> SescIdentification<T, N, P> {
    /// Starts an identification of `selection`; other components keep `prior`.
    pub fn new(selection: Selection<P>, prior: Sesc<T, N>) -> Result<Self, Error> {
        prior.validate()?;
        Ok(Self {
            selection,
            prior,
            ls: LeastSquares::new(),
        })
    }

    /// The regressor rows of one static pose with measured CoP `cop` (world x, y).
    pub fn rows(
        &self,
        kin: &Kinematics<'_, T, N>,
        cop: &Vector2<T>,
    ) -> Result<PoseRows<T, P>, Error> {
        finite_all(cop, Input::MeasuredCop)?;
        let mut fixed = self.prior;
        let mut rows = [SVector::<T, P>::zeros(); 2];
        for (c, comp) in self.selection.components.iter().enumerate() {
            let r = kin
                .rotation(comp.link)
                .ok_or(Error::OutOfRange(Input::SescParameters))?;
            rows[0][c] = r[(0, comp.axis)];
            rows[1][c] = r[(1, comp.axis)];
            set(&mut fixed, comp, T::zero());
        }
        let rest = fixed.com(kin);
        Ok(PoseRows {
            rows,
            omega: [cop.x - rest.x, cop.y - rest.y],
        })
    }

    /// Adds one static pose with measured CoP `cop`.
    pub fn add_pose(&mut self, kin: &Kinematics<'_, T, N>, cop: &Vector2<T>) -> Result<(), Error> {
        let rows = self.rows(kin, cop)?;
        self.add_rows(&rows)
    }

    /// Adds the rows of a pose (e.g. one chosen by [`select_poses`]).
    pub fn add_rows(&mut self, pose: &PoseRows<T, P>) -> Result<(), Error> {
        for (row, b) in pose.rows.iter().zip(pose.omega) {
            finite_all(row, Input::SescParameters)?;
            if !b.is_finite() {
                return Err(Error::NotFinite(Input::MeasuredCop));
            }
        }
        for (row, b) in pose.rows.iter().zip(pose.omega) {
            self.ls.add_row(row, b);
        }
        Ok(())
    }

    /// Number of poses added.
    pub fn poses(&self) -> usize {
        self.ls.rows() / 2
    }

    /// `Φ̂ = W⁺ Ω` (eq. 3), or [`Error::RankDeficient`] when the poses do not
    /// determine every selected component.
    pub fn solve(&self, settings: &RankSettings<T>) -> Result<Identified<T, N>, Error> {
        let solution = self.ls.solve(settings)?;
        let mut sesc = self.prior;
        for (comp, x) in self.selection.components.iter().zip(solution.x.iter()) {
            set(&mut sesc, comp, *x);
        }
        let equations: T = nalgebra::convert(solution.rows.max(1) as f64);
        Ok(Identified {
            sesc,
            rank: solution.rank,
            condition: solution.condition,
            rms_residual: solution.residual / equations.sqrt(),
            poses: solution.rows / 2,
        })
    }
}

fn set<T: Real, const N: usize>(sesc: &mut Sesc<T, N>, comp: &Component, value: T) {
    if let Some(v) = sesc.vector_mut(comp.link) {
        v[comp.axis] = value;
    }
}

/// Greedy D-optimal choice of `chosen.len()` poses from `candidates`.
///
/// Starting from `A = δ I` (δ = 1e-9 of the mean diagonal of the candidates'
/// total information `Σ Wᵢᵀ Wᵢ`), each step adds the candidate that most
/// increases `log det A`, i.e. maximises `det(I₂ + Wᵢ A⁻¹ Wᵢᵀ)`, and then
/// `A += Wᵢᵀ Wᵢ`. Writes the candidate indices into `chosen` in the order
/// picked. Cost O(k · (P³ + c P²)) for k picks from c candidates.
///
/// Errors: more picks than candidates → [`Error::Capacity`]; a non-finite
/// row, or rows so large that `A` overflows (`A` is positive definite
/// otherwise) → [`Error::NotFinite`]`(Input::SescParameters)`.
pub fn select_poses<T: Real, const P: usize>(
    candidates: &[PoseRows<T, P>],
    chosen: &mut [usize],
) -> Result<(), Error> {
    if chosen.len() > candidates.len() {
        return Err(Error::Capacity {
            capacity: candidates.len(),
        });
    }
    let info =
        |p: &PoseRows<T, P>| p.rows[0] * p.rows[0].transpose() + p.rows[1] * p.rows[1].transpose();
    let mut trace = T::zero();
    for c in candidates {
        for row in &c.rows {
            finite_all(row, Input::SescParameters)?;
            trace += row.norm_squared();
        }
    }
    let delta = trace / nalgebra::convert::<f64, T>(P as f64) * nalgebra::convert(1e-9);
    let delta = if delta > T::zero() { delta } else { T::one() };
    let mut a = SMatrix::<T, P, P>::identity() * delta;
    for k in 0..chosen.len() {
        let chol = Cholesky::new(&a).ok_or(Error::NotFinite(Input::SescParameters))?;
        let mut best: Option<(usize, T)> = None;
        for (i, c) in candidates.iter().enumerate() {
            if chosen[..k].contains(&i) {
                continue;
            }
            let y0 = chol.forward(&c.rows[0]);
            let y1 = chol.forward(&c.rows[1]);
            let (g00, g11, g01) = (y0.norm_squared(), y1.norm_squared(), y0.dot(&y1));
            let score = (T::one() + g00) * (T::one() + g11) - g01 * g01;
            if best.is_none_or(|(_, s)| score > s) {
                best = Some((i, score));
            }
        }
        let (i, _) = best.ok_or(Error::Capacity {
            capacity: candidates.len(),
        })?;
        chosen[k] = i;
        a += info(&candidates[i]);
    }
    Ok(())
}
