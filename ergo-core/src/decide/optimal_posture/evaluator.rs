//! The evaluator of the posture problem: everything at one posture
//! (kim2021 eq. 8, 11-19) and its forward differences, as a nonlinear
//! program for the [`Sqp`](crate::decide::sqp::Sqp).

use nalgebra::{Matrix3, SMatrix, SVector, Vector2, Vector3};

use super::Assessment;
use super::problem::{CapacityTerm, Kind, Problem};
use crate::Real;
use crate::assess::muscle::{ARM_JOINTS, manipulability_of_valid};
use crate::body::Side;
use crate::body::kinematics::{Kinematics, Posture};
use crate::body::model::LinkId;
use crate::decide::sqp::{self, Iterate, Nlp};
use crate::error::Error;
use crate::observe::cop::Stance;
use crate::observe::load::HandLoads;
use crate::observe::overloading::overloading_of_valid;
use crate::observe::polygon::SupportPolygon;
use crate::real;

/// One model evaluation.
#[derive(Clone, Copy, Debug)]
pub(super) struct Point<T, const N: usize, const M: usize> {
    pub(super) q: SVector<T, N>,
    torques: SVector<T, N>,
    pub(super) rows: SVector<T, M>,
    capacity: T,
    cop: Vector2<T>,
    pub(super) part: Vector3<T>,
}

impl<T, const N: usize, const M: usize> Iterate<T, N, M> for Point<T, N, M> {
    fn q(&self) -> &SVector<T, N> {
        &self.q
    }

    fn rows(&self) -> &SVector<T, M> {
        &self.rows
    }
}

/// The constraint rows of one optimisation: their bounds and what each
/// stands for.
#[derive(Clone, Copy, Debug)]
pub(super) struct Rows<T, const M: usize> {
    pub(super) bounds: sqp::Rows<T, M>,
    pub(super) kind: [Kind; M],
}

impl<T: Real, const M: usize> Rows<T, M> {
    fn push(&mut self, kind: Kind, lower: T, upper: T) -> Result<(), Error> {
        self.bounds.push(lower, upper)?;
        if let Some(k) = self.kind.get_mut(self.bounds.len - 1) {
            *k = kind;
        }
        Ok(())
    }
}

/// A foot link's world pose.
pub(super) type Pose<T> = (LinkId, Matrix3<T>, Vector3<T>);

/// What one optimisation fixes at its start, owned so that it can resume
/// over calls: the start's base pose, the feet, the support polygon, the
/// rows, the weights of eq. 9, and the evaluations so far.
#[derive(Clone, Debug)]
pub(super) struct Frame<T, const N: usize, const M: usize> {
    /// The start posture's base rotation `R0` and position `x0` (world).
    pub(super) base: (Matrix3<T>, Vector3<T>),
    /// The supporting foot's link and its world pose.
    pub(super) anchor: Pose<T>,
    /// In double support, the other foot's link and its world pose.
    closure: Option<Pose<T>>,
    polygon: SupportPolygon<T>,
    pub(super) rows: Rows<T, M>,
    pub(super) weights: SVector<T, N>,
    pub(super) evaluations: usize,
}

fn foot_pose<T: Real, const N: usize>(
    kin: &Kinematics<'_, T, N>,
    side: Side,
) -> Result<Pose<T>, Error> {
    let link = kin.model().foot(side)?.link;
    match (kin.rotation(link), kin.origin(link)) {
        (Some(r), Some(o)) => Ok((link, r, o)),
        _ => Err(Error::MissingFoot(side)),
    }
}

/// `½ vee(R Rₜᵀ − Rₜ Rᵀ)`: the rotation vector from `Rₜ` to `R` for small angles.
fn rotation_error<T: Real>(r: &Matrix3<T>, target: &Matrix3<T>) -> Vector3<T> {
    let s = r * target.transpose();
    let half: T = real(0.5);
    Vector3::new(
        s[(2, 1)] - s[(1, 2)],
        s[(0, 2)] - s[(2, 0)],
        s[(1, 0)] - s[(0, 1)],
    ) * half
}

/// +∞ in `T`.
fn inf<T: Real>() -> T {
    real(f64::INFINITY)
}

impl<T: Real, const N: usize, const M: usize> Frame<T, N, M> {
    /// Validates `problem` and fixes the base pose, the feet and the rows of
    /// the worker standing as in `start` (one forward pass), no weights
    /// yet; with the workspaces for `problem`, the body's posed in `start`.
    pub(super) fn new<'m>(
        problem: &Problem<'m, T, N>,
        start: &Posture<T, N>,
    ) -> Result<(Self, Workspace<'m, T, N>), Error> {
        problem.validate()?;
        let mut kin = Kinematics::unposed(problem.model);
        kin.update(start)?;
        let (anchor_side, other) = match problem.stance {
            Stance::Single(s) => (s, None),
            Stance::Double => (Side::Right, Some(Side::Left)),
        };
        let anchor = foot_pose(&kin, anchor_side)?;
        let closure = other.map(|s| foot_pose(&kin, s)).transpose()?;
        let polygon = SupportPolygon::of_feet(&kin, problem.stance)?;
        let mut rows = Rows {
            bounds: sqp::Rows::new(),
            kind: [Kind::Capacity; M],
        };
        if closure.is_some() {
            for i in 0..6 {
                rows.push(Kind::FootClosure(i), T::zero(), T::zero())?;
            }
        }
        for (i, h) in polygon.half_planes().iter().enumerate() {
            rows.push(Kind::Support(i), -inf::<T>(), h.offset - problem.cop_margin)?;
        }
        if let Some(b) = &problem.part_box {
            for i in 0..3 {
                rows.push(Kind::PartBox(i), b.lower[i], b.upper[i])?;
            }
        }
        if let Some(CapacityTerm::AtLeast(t)) = problem.capacity.map(|c| c.term) {
            rows.push(Kind::Capacity, t, inf::<T>())?;
        }
        if let Some(o) = &problem.orientation {
            rows.push(Kind::Orientation, o.tolerance().cos(), inf::<T>())?;
        }
        let frame = Self {
            base: (*kin.base_rotation(), kin.base_position()),
            anchor,
            closure,
            polygon,
            rows,
            weights: SVector::zeros(),
            evaluations: 0,
        };
        Ok((frame, Workspace::with(problem, kin)))
    }
}

/// The kinematic workspaces of an [`Evaluator`]: the body's and, with a
/// capacity, the arm's. Every evaluation poses them before it reads them.
pub(super) struct Workspace<'m, T, const N: usize> {
    kin: Kinematics<'m, T, N>,
    arm: Option<Kinematics<'m, T, ARM_JOINTS>>,
}

impl<'m, T: Real, const N: usize> Workspace<'m, T, N> {
    /// Workspaces for `problem`, no forward pass.
    pub(super) fn new(problem: &Problem<'m, T, N>) -> Self {
        Self::with(problem, Kinematics::unposed(problem.model))
    }

    /// The body's workspace `kin` and one of the arm.
    fn with(problem: &Problem<'m, T, N>, kin: Kinematics<'m, T, N>) -> Self {
        Self {
            kin,
            arm: problem.capacity.map(|c| Kinematics::unposed(c.model)),
        }
    }
}

/// The forward-difference Jacobians of one linearisation: of ΔΓ, of the
/// rows and of `M̃`. Kept from one linearisation to the next, each
/// overwriting every entry.
#[derive(Clone, Debug)]
pub(super) struct Differences<T, const N: usize, const M: usize> {
    torques: SMatrix<T, N, N>,
    rows: SMatrix<T, M, N>,
    capacity: SVector<T, N>,
}

impl<T: Real, const N: usize, const M: usize> Differences<T, N, M> {
    pub(super) fn new() -> Self {
        Self {
            torques: SMatrix::zeros(),
            rows: SMatrix::zeros(),
            capacity: SVector::zeros(),
        }
    }
}

/// The model of one optimisation: the problem, its kinematic workspaces,
/// the [`Frame`] fixed at its start and the buffers of the differences.
pub(super) struct Evaluator<'a, 'm, T, const N: usize, const M: usize> {
    pub(super) problem: &'a Problem<'m, T, N>,
    ws: &'a mut Workspace<'m, T, N>,
    pub(super) frame: &'a mut Frame<T, N, M>,
    differences: &'a mut Differences<T, N, M>,
    /// Relative step of the forward differences.
    step: T,
}

impl<'a, 'm, T: Real, const N: usize, const M: usize> Evaluator<'a, 'm, T, N, M> {
    /// The evaluator of `problem` (validated by [`Frame::new`]) in the
    /// workspaces `ws`.
    pub(super) fn new(
        problem: &'a Problem<'m, T, N>,
        frame: &'a mut Frame<T, N, M>,
        ws: &'a mut Workspace<'m, T, N>,
        differences: &'a mut Differences<T, N, M>,
        step: T,
    ) -> Self {
        Self {
            problem,
            ws,
            frame,
            differences,
            step,
        }
    }

    /// The body at angles `q`, the supporting foot kept in place.
    fn stand(&mut self, q: &SVector<T, N>) -> Result<(), Error> {
        self.ws.kin.update(&Posture {
            q: *q,
            ..Posture::zero()
        })?;
        let (link, r, o) = &self.frame.anchor;
        self.ws.kin.anchor(*link, r, o)
    }

    /// The posture with angles `q`, the supporting foot kept in place.
    pub(super) fn posture(&mut self, q: &SVector<T, N>) -> Result<Posture<T, N>, Error> {
        self.stand(q)?;
        Ok(self.ws.kin.posture())
    }

    /// Everything at `q`, the supporting foot kept in place.
    pub(super) fn eval(&mut self, q: &SVector<T, N>) -> Result<Point<T, N, M>, Error> {
        let capacity = self.capacity(q)?;
        self.eval_with(q, capacity)
    }

    /// [`Evaluator::eval`] with `M̃` given (it depends only on the arm joints).
    fn eval_with(&mut self, q: &SVector<T, N>, capacity: T) -> Result<Point<T, N, M>, Error> {
        self.frame.evaluations += 1;
        let p = self.problem;
        self.stand(q)?;
        let kin = &self.ws.kin;
        let loads = HandLoads::tool(kin, p.hand, &p.tool, &p.env)?;
        let zero = Vector3::zeros();
        let o = overloading_of_valid(kin, p.sesc, &loads, p.stance, &zero, &p.env)?;
        let cop = Vector2::new(o.with.cop.x, o.with.cop.y);
        let part = kin.hand(p.hand)?;
        let mut rows = SVector::zeros();
        let mut n = 0;
        if let Some((link, r_t, o_t)) = &self.frame.closure {
            let (r, o) = match (kin.rotation(*link), kin.origin(*link)) {
                (Some(r), Some(o)) => (r, o),
                _ => return Err(Error::MissingFoot(Side::Left)),
            };
            let e = rotation_error(&r, r_t);
            let d = o - o_t;
            for i in 0..3 {
                rows[i] = d[i];
                rows[3 + i] = e[i];
            }
            n = 6;
        }
        for h in self.frame.polygon.half_planes().iter() {
            rows[n] = h.normal.dot(&cop);
            n += 1;
        }
        if p.part_box.is_some() {
            for i in 0..3 {
                rows[n + i] = part[i];
            }
            n += 3;
        }
        if let Some(CapacityTerm::AtLeast(_)) = p.capacity.map(|c| c.term) {
            rows[n] = capacity;
            n += 1;
        }
        if let Some(o) = &p.orientation {
            let link = p.model.hand(p.hand)?.link;
            let r = kin.rotation(link).ok_or(Error::MissingHand(p.hand))?;
            rows[n] = o.cosine(&r);
        }
        Ok(Point {
            q: *q,
            torques: o.torques,
            rows,
            capacity,
            cop,
            part,
        })
    }

    /// `M̃ = M / M_max` of the arm at the body's angles; 0 when singular.
    fn capacity(&mut self, q: &SVector<T, N>) -> Result<T, Error> {
        let (Some(c), Some(arm)) = (&self.problem.capacity, &mut self.ws.arm) else {
            return Ok(T::zero());
        };
        let qa = SVector::from(c.joints.map(|j| j.map_or(T::zero(), |j| q[j])));
        arm.update(&Posture {
            q: qa,
            ..Posture::zero()
        })?;
        let all = core::array::from_fn(|i| i);
        match manipulability_of_valid(arm, self.problem.hand, all, c.muscles) {
            Ok(m) => Ok(m.normalized(c.max)),
            Err(Error::Singular(_)) => Ok(T::zero()),
            Err(e) => Err(e),
        }
    }

    /// The objective weight of the capacity term, 0 if there is none.
    fn capacity_weight(&self) -> T {
        match self.problem.capacity.map(|c| c.term) {
            Some(CapacityTerm::Objective(w)) => w,
            _ => T::zero(),
        }
    }

    /// `f = ½ Σ w_k ΔΓ_k² (+ ½ w_M (1 − M̃)²)` (eq. 9).
    pub(super) fn objective(&self, x: &Point<T, N, M>) -> T {
        let half: T = real(0.5);
        let w = &self.frame.weights;
        let torque: T = (0..N)
            .map(|k| w[k] * x.torques[k] * x.torques[k])
            .fold(T::zero(), |a, b| a + b);
        let miss = T::one() - x.capacity;
        half * (torque + self.capacity_weight() * miss * miss)
    }

    /// The ergonomic quantities at `x`.
    pub(super) fn assess(&self, x: &Point<T, N, M>) -> Assessment<T, N> {
        Assessment {
            torques: x.torques,
            objective: self.objective(x),
            capacity: self.problem.capacity.map(|_| x.capacity),
            cop: x.cop,
            part: x.part,
        }
    }

    /// Fixes the weights of eq. 9 from the torques at `x`.
    pub(super) fn weigh(&mut self, x: &Point<T, N, M>) {
        self.frame.weights = self.problem.limits.weights(&x.torques);
    }

    /// Largest row violation at `x`.
    pub(super) fn violation(&self, x: &Point<T, N, M>) -> T {
        self.frame.rows.bounds.violation(&x.rows).1
    }

    /// Whether `M̃` depends on joint `j` (one of [`ArmCapacity::joints`](super::ArmCapacity::joints)).
    fn moves_arm(&self, j: usize) -> bool {
        self.problem
            .capacity
            .is_some_and(|c| c.joints.contains(&Some(j)))
    }

    /// Forward-difference Jacobians of ΔΓ, the rows and `M̃` at `x`, with
    /// step `h (1 + |q_j|)`, into [`Differences`]. `M̃` is re-evaluated only
    /// for the arm joints: its column is exactly zero elsewhere.
    fn differences(&mut self, x: &Point<T, N, M>) -> Result<(), Error> {
        for j in 0..N {
            let h = self.step * (T::one() + x.q[j].abs());
            let mut q = x.q;
            q[j] += h;
            let y = if self.moves_arm(j) {
                self.eval(&q)?
            } else {
                self.eval_with(&q, x.capacity)?
            };
            let d = &mut *self.differences;
            d.torques.set_column(j, &((y.torques - x.torques) / h));
            d.rows.set_column(j, &((y.rows - x.rows) / h));
            d.capacity[j] = (y.capacity - x.capacity) / h;
        }
        Ok(())
    }
}

/// The Gauss–Newton matrix of the objective, `Jᵀ W J + w_M ∇M̃ ∇M̃ᵀ`.
fn gauss_newton<T: Real, const N: usize>(
    jt: &SMatrix<T, N, N>,
    weights: &SVector<T, N>,
    jc: &SVector<T, N>,
    wm: T,
) -> SMatrix<T, N, N> {
    let mut wj = *jt;
    for (k, mut row) in wj.row_iter_mut().enumerate() {
        row *= weights[k];
    }
    jt.tr_mul(&wj) + jc * jc.transpose() * wm
}

impl<T: Real, const N: usize, const M: usize> Nlp<T, N, M> for Evaluator<'_, '_, T, N, M> {
    type Point = Point<T, N, M>;

    fn evaluate(&mut self, q: &SVector<T, N>) -> Result<Point<T, N, M>, Error> {
        self.eval(q)
    }

    fn objective(&self, x: &Point<T, N, M>) -> T {
        Evaluator::objective(self, x)
    }

    /// `∇f = Jᵀ W ΔΓ − w_M (1 − M̃) ∇M̃` and the rows' Jacobian by forward
    /// differences (`N` evaluations); the Hessian model is
    /// [`gauss_newton`].
    fn linearise(
        &mut self,
        x: &Point<T, N, M>,
        hessian: Option<&mut SMatrix<T, N, N>>,
    ) -> Result<(SVector<T, N>, SMatrix<T, M, N>), Error> {
        self.differences(x)?;
        let wm = self.capacity_weight();
        let weights = &self.frame.weights;
        let Differences {
            torques: jt,
            rows: jr,
            capacity: jc,
        } = &*self.differences;
        let mut grad = jt.tr_mul(&weights.component_mul(&x.torques));
        if wm > T::zero() {
            grad -= jc * (wm * (T::one() - x.capacity));
        }
        if let Some(h) = hessian {
            *h = gauss_newton(jt, weights, jc, wm);
        }
        Ok((grad, *jr))
    }

    fn lower(&self) -> &SVector<T, N> {
        &self.problem.lower
    }

    fn upper(&self) -> &SVector<T, N> {
        &self.problem.upper
    }

    fn rows(&self) -> &sqp::Rows<T, M> {
        &self.frame.rows.bounds
    }

    fn evaluations(&self) -> usize {
        self.frame.evaluations
    }
}
