//! Forward kinematics, Jacobians, centre of mass and static joint torques.
//!
//! One pass over the tree ([`Kinematics::update`]) computes every link pose,
//! every joint axis and the mass moments of every subtree, all in the base
//! frame Σ0; everything else (frames, Jacobians, CoM, CoM Jacobian, gravity
//! and static torques) is read off that pass without revisiting the
//! trigonometry, and turned into world axes only where it is returned.
//! Jacobians are written into storage the caller owns
//! ([`Kinematics::jacobian`]), so a control cycle neither builds nor moves
//! them.
//!
//! A **planar** model (every joint about ±y of Σ0, like the sagittal preset)
//! takes a fast path: every link rotation in Σ0 is a rotation about y, so
//! the pass composes angles and moves points in the x–z plane (4
//! multiplications per point instead of 9, none per rotation), its Jacobian
//! columns skip the cross products with a general axis, and a wrench's
//! joint torques form only their y component.
//!
//! Generalised coordinates are `q = [x0, θ0, q_h]` (kim2021 §2.2); their
//! velocities are `[ẋ0, ω0, q̇_h]` with the base linear velocity `ẋ0` and
//! angular velocity `ω0` both in world axes. Jacobians therefore have a 6×6
//! base block and a 6×N joint block; their rows are `vx vy vz ωx ωy ωz` of
//! the point, world-aligned. A generalised force is the dual: a base force
//! and moment about `x0` (world axes), and a torque per joint.
//!
//! ```
//! use ergo_core::body::anthropometry::{Anthropometry, Sex};
//! use ergo_core::body::environment::Environment;
//! use ergo_core::body::kinematics::{Jacobian, Kinematics, Posture};
//! use ergo_core::body::Side;
//! use ergo_core::body::presets::whole_body;
//!
//! let a = Anthropometry::<f32>::de_leva(Sex::Female, 62.0, 1.65)?;
//! let model = whole_body::model(&a)?;
//! let kin = Kinematics::compute(&model, &Posture::zero())?;
//! let mut j = Jacobian::zeros();
//! kin.hand_jacobian(Side::Left, &mut j)?; // 6 × (6 + 23), world-aligned
//! assert_eq!(j.joints.ncols(), 23);
//! // In the symmetric neutral pose gravity does not bend the lumbar joint.
//! let g = kin.gravity(&Environment::default());
//! assert!(g.joints[whole_body::LUMBAR].abs() < 1e-4);
//! # Ok::<(), ergo_core::Error>(())
//! ```

use nalgebra::{Matrix3, Matrix6, Rotation3, SMatrix, SVector, UnitQuaternion, Vector3};

use crate::Real;
use crate::body::Side;
use crate::body::environment::Environment;
use crate::body::model::{AxisKind, BodyModel, LinkId};
use crate::error::{Error, Input, finite_all};
use crate::real;

/// A posture: base pose and joint angles.
#[derive(Clone, Copy, Debug)]
pub struct Posture<T, const N: usize> {
    /// Position `x0` of Σ0 in the world frame (m).
    pub position: Vector3<T>,
    /// Orientation `θ0` of Σ0 in the world frame.
    pub orientation: UnitQuaternion<T>,
    /// Joint angles `q_h` (rad).
    pub q: SVector<T, N>,
}

impl<T: Real, const N: usize> PartialEq for Posture<T, N> {
    fn eq(&self, other: &Self) -> bool {
        self.position == other.position
            && self.orientation == other.orientation
            && self.q == other.q
    }
}

impl<T: Real, const N: usize> Posture<T, N> {
    /// Base at the origin, level, all joints at zero (neutral standing).
    pub fn zero() -> Self {
        Self {
            position: Vector3::zeros(),
            orientation: UnitQuaternion::identity(),
            q: SVector::zeros(),
        }
    }

    /// A level base at `position` with joint angles `q`.
    pub fn new(position: Vector3<T>, q: SVector<T, N>) -> Self {
        Self {
            position,
            orientation: UnitQuaternion::identity(),
            q,
        }
    }

    /// Joint angles `q` with the foot on `side` where the neutral standing
    /// pose puts it (zero posture, heel on the ground plane z = 0): the
    /// pelvis placed by [`Kinematics::anchor`].
    pub fn standing(model: &BodyModel<T, N>, side: Side, q: &SVector<T, N>) -> Result<Self, Error> {
        let mut kin = Kinematics::compute(model, &Self::zero())?;
        let (heel, _) = kin.heel_toe(side)?;
        let link = model.foot(side)?.link;
        let (Some(rotation), Some(origin)) = (kin.rotation(link), kin.origin(link)) else {
            return Err(Error::MissingFoot(side));
        };
        kin.update(&Self {
            q: *q,
            ..Self::zero()
        })?;
        kin.anchor(link, &rotation, &(origin - Vector3::z() * heel.z))?;
        Ok(kin.posture())
    }

    /// Checks that every number is finite and the quaternion has unit norm
    /// (within 1e-3, so that an `f32` quaternion read off a sensor passes).
    pub fn validate(&self) -> Result<(), Error> {
        self.check().map(|_| ())
    }

    /// [`Posture::validate`], returning the quaternion's norm.
    fn check(&self) -> Result<T, Error> {
        finite_all(&self.position, Input::BasePosition)?;
        let quat = self.orientation.as_ref().coords;
        finite_all(&quat, Input::BaseOrientation)?;
        let norm = quat.norm();
        if (norm - T::one()).abs() > real(1e-3) {
            return Err(Error::OutOfRange(Input::BaseOrientation));
        }
        if let Some(i) = self.q.iter().position(|q| !q.is_finite()) {
            return Err(Error::NotFinite(Input::JointAngle(i)));
        }
        Ok(norm)
    }
}

/// A force and a moment, both in world axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wrench<T> {
    /// Force (N).
    pub force: Vector3<T>,
    /// Moment (N·m) about the point the wrench is attached to.
    pub moment: Vector3<T>,
}

impl<T: Real> Wrench<T> {
    /// A pure force.
    pub fn force(force: Vector3<T>) -> Self {
        Self {
            force,
            moment: Vector3::zeros(),
        }
    }

    /// The zero wrench.
    pub fn zero() -> Self {
        Self::force(Vector3::zeros())
    }

    /// The same wrench moved from point `from` to point `to`: the force is
    /// unchanged, the moment gains `(from − to) × f`.
    pub fn shifted(&self, from: &Vector3<T>, to: &Vector3<T>) -> Self {
        Self {
            force: self.force,
            moment: self.moment + (from - to).cross(&self.force),
        }
    }
}

impl<T: Real> core::ops::Add for Wrench<T> {
    type Output = Self;
    fn add(self, rhs: Self) -> Self {
        Self {
            force: self.force + rhs.force,
            moment: self.moment + rhs.moment,
        }
    }
}

impl<T: Real> core::ops::Neg for Wrench<T> {
    type Output = Self;
    fn neg(self) -> Self {
        Self {
            force: -self.force,
            moment: -self.moment,
        }
    }
}

impl<T: Real> core::ops::Mul<T> for Wrench<T> {
    type Output = Self;
    fn mul(self, k: T) -> Self {
        Self {
            force: self.force * k,
            moment: self.moment * k,
        }
    }
}

/// A generalised force: base force and moment about `x0`, and joint torques.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeneralizedForce<T, const N: usize> {
    /// Force (first three) and moment about `x0` (last three), world axes.
    pub base: SVector<T, 6>,
    /// One torque per joint (N·m).
    pub joints: SVector<T, N>,
}

impl<T: Real, const N: usize> GeneralizedForce<T, N> {
    /// All zero.
    pub fn zero() -> Self {
        Self {
            base: SVector::zeros(),
            joints: SVector::zeros(),
        }
    }
}

/// A geometric Jacobian of a point: rows `vx vy vz ωx ωy ωz`, world-aligned.
/// [`Kinematics::jacobian`] fills it in place.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jacobian<T, const N: usize> {
    /// Columns for the base velocity `[ẋ0, ω0]`.
    pub base: Matrix6<T>,
    /// Columns for the joint velocities `q̇_h`.
    pub joints: SMatrix<T, 6, N>,
}

impl<T: Real, const N: usize> Jacobian<T, N> {
    /// All zero: storage for [`Kinematics::jacobian`].
    pub fn zeros() -> Self {
        Self {
            base: Matrix6::zeros(),
            joints: SMatrix::zeros(),
        }
    }
}

/// The Jacobian of the whole-body centre of mass (3 rows).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComJacobian<T, const N: usize> {
    /// Columns for the base velocity `[ẋ0, ω0]`.
    pub base: SMatrix<T, 3, 6>,
    /// Columns for the joint velocities.
    pub joints: SMatrix<T, 3, N>,
}

/// The kinematic state of a model in one posture.
///
/// Link poses, joint axes and mass moments are kept in the base frame Σ0
/// (origin at `x0`); the accessors return world quantities.
#[derive(Clone, Copy, Debug)]
pub struct Kinematics<'m, T, const N: usize> {
    model: &'m BodyModel<T, N>,
    base_rotation: Matrix3<T>,
    base_position: Vector3<T>,
    /// Link rotations in Σ0.
    rotation: [Matrix3<T>; N],
    /// Joint centres in Σ0.
    origin: [Vector3<T>; N],
    /// Joint axes in Σ0.
    axis: [Vector3<T>; N],
    /// Σ m_k c_k over the subtree moved by each joint, in Σ0.
    moment: [Vector3<T>; N],
    /// Whole-body CoM in Σ0.
    com: Vector3<T>,
    /// `R0 C_M`: the CoM relative to `x0`, world axes (the lever of the
    /// base columns of the CoM Jacobian and of gravity).
    com_arm: Vector3<T>,
    /// The joint angles of the last update.
    q: SVector<T, N>,
}

impl<'m, T: Real, const N: usize> Kinematics<'m, T, N> {
    /// The kinematic state of `model` in `posture`: [`Kinematics::new`] then
    /// [`Kinematics::update`].
    pub fn compute(model: &'m BodyModel<T, N>, posture: &Posture<T, N>) -> Result<Self, Error> {
        let mut kin = Self::new(model);
        kin.update(posture)?;
        Ok(kin)
    }

    /// The state of `model` in the zero posture, to be [`update`](Self::update)d
    /// every control cycle.
    pub fn new(model: &'m BodyModel<T, N>) -> Self {
        let mut kin = Self::unposed(model);
        kin.forward(&SVector::zeros());
        kin
    }

    /// [`Kinematics::new`] without its forward pass: a workspace that is
    /// [`update`](Self::update)d before it is read (an update overwrites
    /// everything the forward pass computes). Until then it describes no
    /// posture: every link pose is the base's, the mass moments are zero.
    pub(crate) fn unposed(model: &'m BodyModel<T, N>) -> Self {
        Self {
            model,
            base_rotation: Matrix3::identity(),
            base_position: Vector3::zeros(),
            rotation: [Matrix3::identity(); N],
            origin: [Vector3::zeros(); N],
            // The zero posture's axes; on a planar model they never change.
            axis: core::array::from_fn(|i| model.joints()[i].axis),
            moment: [Vector3::zeros(); N],
            com: Vector3::zeros(),
            com_arm: Vector3::zeros(),
            q: SVector::zeros(),
        }
    }

    /// The forward pass for a new posture, in place: every link pose and
    /// subtree mass moment, in Σ0. `R_i = R_parent Rot(u_i, q_i)`,
    /// `o_i = o_parent + R_parent d_i`, and the whole-body CoM
    /// `C_M = x0 + R0 Σ m_k c_k / M`.
    ///
    /// A posture that fails [`Posture::validate`] is refused and leaves the
    /// state unchanged.
    pub fn update(&mut self, posture: &Posture<T, N>) -> Result<(), Error> {
        let norm = posture.check()?;
        let unit = UnitQuaternion::new_unchecked(posture.orientation.into_inner() / norm);
        self.base_rotation = *unit.to_rotation_matrix().matrix();
        self.base_position = posture.position;
        self.q = posture.q;
        self.forward(&posture.q);
        Ok(())
    }

    fn forward(&mut self, q: &SVector<T, N>) {
        if self.model.is_planar() {
            self.forward_planar(q);
        } else {
            self.forward_general(q);
        }
        let model = self.model;
        let base = model.base();
        let mut total = base.com * base.mass;
        for i in (0..N).rev() {
            let m = self.moment[i];
            match model.joints()[i].parent {
                LinkId::Joint(p) => self.moment[p] += m,
                LinkId::Base => total += m,
            }
        }
        self.com = total / model.total_mass();
        self.com_arm = self.base_rotation * self.com;
    }

    /// Every joint about ±y: each link rotation in Σ0 is `R_y(θ)`, composed
    /// by angle addition; points move in the x–z plane. The axes `±e_y` do
    /// not depend on the posture and were set by [`Kinematics::new`].
    fn forward_planar(&mut self, q: &SVector<T, N>) {
        let model = self.model;
        for (i, joint) in model.joints().iter().enumerate() {
            let (s, c) = q[i].sin_cos();
            let s = s * self.axis[i].y;
            let ((cp, sp), op) = match joint.parent {
                LinkId::Base => ((T::one(), T::zero()), Vector3::zeros()),
                LinkId::Joint(p) => (
                    (self.rotation[p][(0, 0)], self.rotation[p][(0, 2)]),
                    self.origin[p],
                ),
            };
            let (ci, si) = (cp * c - sp * s, sp * c + cp * s);
            let origin = op + rotate_y(cp, sp, &joint.origin);
            let link = &model.links()[i];
            self.moment[i] = (origin + rotate_y(ci, si, &link.com)) * link.mass;
            self.rotation[i] = rotation_y(ci, si);
            self.origin[i] = origin;
        }
    }

    fn forward_general(&mut self, q: &SVector<T, N>) {
        let model = self.model;
        let identity = Matrix3::identity();
        let zero = Vector3::zeros();
        for (i, joint) in model.joints().iter().enumerate() {
            let (s, c) = q[i].sin_cos();
            let (rotation, origin, axis) = {
                let (rp, op) = match joint.parent {
                    LinkId::Base => (&identity, &zero),
                    LinkId::Joint(p) => (&self.rotation[p], &self.origin[p]),
                };
                let origin = op + rp * joint.origin;
                match model.axis_kind(i) {
                    AxisKind::Coordinate { index, negative } => {
                        let (s, a) = (if negative { -s } else { s }, rp.column(index));
                        let axis = if negative { -a } else { a.into_owned() };
                        (rotate_columns(rp, index, s, c), origin, axis)
                    }
                    AxisKind::General => (
                        rp * rotation_about(&joint.axis, s, c),
                        origin,
                        rp * joint.axis,
                    ),
                }
            };
            let link = &model.links()[i];
            self.moment[i] = (origin + rotation * link.com) * link.mass;
            self.rotation[i] = rotation;
            self.origin[i] = origin;
            self.axis[i] = axis;
        }
    }

    /// The model this state belongs to.
    pub fn model(&self) -> &'m BodyModel<T, N> {
        self.model
    }

    /// The joint angles of the posture.
    pub fn q(&self) -> &SVector<T, N> {
        &self.q
    }

    /// Position `x0` of the base.
    pub fn base_position(&self) -> Vector3<T> {
        self.base_position
    }

    /// Orientation `R0` of the base (base to world).
    pub fn base_rotation(&self) -> &Matrix3<T> {
        &self.base_rotation
    }

    /// Moves the base so that `link` has world orientation `rotation` and
    /// its origin is at `origin`, keeping the joint angles: `R0 = R_W R_bᵀ`,
    /// `x0 = o_W − R0 o_b` for the link's pose `(R_b, o_b)` in Σ0. This is
    /// how a standing body is posed: the supporting foot stays where it is
    /// and the pelvis follows the legs. Costs no forward pass, since the
    /// state is kept in Σ0.
    pub fn anchor(
        &mut self,
        link: LinkId,
        rotation: &Matrix3<T>,
        origin: &Vector3<T>,
    ) -> Result<(), Error> {
        finite_all(rotation, Input::BaseOrientation)?;
        finite_all(origin, Input::BasePosition)?;
        let (r_b, o_b) = match link {
            LinkId::Base => (Matrix3::identity(), Vector3::zeros()),
            LinkId::Joint(i) => match self.in_base(i) {
                Some((r, o)) => (*r, *o),
                None => return Err(Error::OutOfRange(Input::JointParent(i))),
            },
        };
        self.base_rotation = rotation * r_b.transpose();
        self.base_position = origin - self.base_rotation * o_b;
        self.com_arm = self.base_rotation * self.com;
        Ok(())
    }

    /// The posture of this state: base pose and joint angles.
    pub fn posture(&self) -> Posture<T, N> {
        Posture {
            position: self.base_position,
            orientation: UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
                self.base_rotation,
            )),
            q: self.q,
        }
    }

    /// Rotation and origin of a link moved by joint `i`, in the base frame Σ0.
    pub fn in_base(&self, i: usize) -> Option<(&Matrix3<T>, &Vector3<T>)> {
        Some((self.rotation.get(i)?, self.origin.get(i)?))
    }

    /// A world vector in Σ0 axes.
    fn vector_in_base(&self, v: &Vector3<T>) -> Vector3<T> {
        self.base_rotation.tr_mul(v)
    }

    /// A world point relative to `x0`, in Σ0 axes.
    fn point_to_base(&self, p: &Vector3<T>) -> Vector3<T> {
        self.vector_in_base(&(p - self.base_position))
    }

    /// Orientation (rotation matrix, link to world) of a link.
    pub fn rotation(&self, link: LinkId) -> Option<Matrix3<T>> {
        match link {
            LinkId::Base => Some(self.base_rotation),
            LinkId::Joint(i) => Some(self.base_rotation * self.rotation.get(i)?),
        }
    }

    /// World position of a link frame's origin (the joint centre).
    pub fn origin(&self, link: LinkId) -> Option<Vector3<T>> {
        match link {
            LinkId::Base => Some(self.base_position),
            LinkId::Joint(i) => Some(self.base_position + self.base_rotation * self.origin.get(i)?),
        }
    }

    /// World direction of joint `i`'s axis.
    pub fn axis(&self, i: usize) -> Option<Vector3<T>> {
        Some(self.base_rotation * self.axis.get(i)?)
    }

    /// World position of a point given in a link frame.
    #[inline(always)]
    pub fn point(&self, link: LinkId, local: &Vector3<T>) -> Option<Vector3<T>> {
        let in_base = match link {
            LinkId::Base => *local,
            LinkId::Joint(i) if self.model.is_planar() => {
                let r = self.rotation.get(i)?;
                self.origin[i] + rotate_y(r[(0, 0)], r[(0, 2)], local)
            }
            LinkId::Joint(i) => self.origin.get(i)? + self.rotation.get(i)? * local,
        };
        Some(self.base_position + self.base_rotation * in_base)
    }

    /// World position of the grip point of the hand on `side`.
    #[inline(always)]
    pub fn hand(&self, side: Side) -> Result<Vector3<T>, Error> {
        let hand = self.model.hand(side)?;
        self.point(hand.link, &hand.grip)
            .ok_or(Error::MissingHand(side))
    }

    /// World positions of the heel and toe points of the foot on `side`.
    #[inline(always)]
    pub fn heel_toe(&self, side: Side) -> Result<(Vector3<T>, Vector3<T>), Error> {
        let foot = self.model.foot(side)?;
        let at = |p| self.point(foot.link, p).ok_or(Error::MissingFoot(side));
        Ok((at(&foot.heel)?, at(&foot.toe)?))
    }

    /// Whole-body centre of mass `C_M` (world).
    pub fn com(&self) -> Vector3<T> {
        self.base_position + self.com_arm
    }

    /// Joint `j`'s Jacobian column for the lever `r` (Σ0) in the axes of
    /// `r0` (the base rotation, possibly scaled): `(r0 (a_j × r), r0 a_j)`.
    /// On a planar model `a_j = ±e_y`, so this takes columns x, y and z of
    /// `r0` instead of a cross and two products.
    #[inline(always)]
    fn column(&self, r0: &Matrix3<T>, j: usize, r: &Vector3<T>) -> (Vector3<T>, Vector3<T>) {
        if self.model.is_planar() {
            let a = self.axis[j].y;
            let (x, y, z) = (r0.column(0), r0.column(1), r0.column(2));
            ((x * r.z - z * r.x) * a, y * a)
        } else {
            (r0 * self.axis[j].cross(r), r0 * self.axis[j])
        }
    }

    /// `S_j − M_j o_j` in Σ0: the mass-weighted lever arm of the subtree
    /// moved by joint `j` about the joint.
    fn subtree_lever(&self, j: usize) -> Vector3<T> {
        self.moment[j] - self.origin[j] * self.model.subtree_mass(j)
    }

    /// Joint `j`'s torque `a_j · (m + r × f)` for the wrench `(f, m)` at
    /// the lever `r`, all in Σ0; on a planar model `a_j = ±e_y`, so only
    /// the y component is formed.
    #[inline(always)]
    fn torque(&self, j: usize, r: &Vector3<T>, f: &Vector3<T>, m: &Vector3<T>) -> T {
        if self.model.is_planar() {
            self.axis[j].y * (m.y + r.z * f.x - r.x * f.z)
        } else {
            self.axis[j].dot(&(m + r.cross(f)))
        }
    }

    /// The geometric Jacobian of the world point `p` moving with `link`,
    /// written into `out` (caller-owned, so that a control cycle neither
    /// builds nor moves the 6×(6+N) matrix; every entry is overwritten).
    ///
    /// Column of joint `j` on the link's chain: `[a_j × (p − o_j); a_j]`,
    /// zero off the chain; base block `[[I, −[p − x0]×], [0, I]]`. `None`
    /// (and `out` unchanged) if the model has no such link.
    #[inline]
    pub fn jacobian(&self, link: LinkId, p: &Vector3<T>, out: &mut Jacobian<T, N>) -> Option<()> {
        if let LinkId::Joint(i) = link {
            self.rotation.get(i)?;
        }
        out.base = Matrix6::identity();
        out.base
            .fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-(p - self.base_position).cross_matrix()));
        out.joints = SMatrix::zeros();
        let p0 = self.point_to_base(p);
        for j in self.model.chain(link) {
            let (v, a) = self.column(&self.base_rotation, j, &(p0 - self.origin[j]));
            out.joints.fixed_view_mut::<3, 1>(0, j).copy_from(&v);
            out.joints.fixed_view_mut::<3, 1>(3, j).copy_from(&a);
        }
        Some(())
    }

    /// The Jacobian of the grip point of the hand on `side`, written into
    /// `out` as by [`Kinematics::jacobian`].
    pub fn hand_jacobian(&self, side: Side, out: &mut Jacobian<T, N>) -> Result<(), Error> {
        let link = self.model.hand(side)?.link;
        let p = self.hand(side)?;
        self.jacobian(link, &p, out).ok_or(Error::MissingHand(side))
    }

    /// The Jacobian of the whole-body CoM.
    ///
    /// Column of joint `j`: `a_j × (S_j − M_j o_j) / M`, with `M_j` the mass
    /// and `S_j = Σ m_k c_k` the mass moment of the subtree moved by `j`.
    pub fn com_jacobian(&self) -> ComJacobian<T, N> {
        let total = self.model.total_mass();
        let mut base = SMatrix::<T, 3, 6>::zeros();
        base.fixed_view_mut::<3, 3>(0, 0).fill_with_identity();
        let arm = self.com_arm;
        base.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-arm.cross_matrix()));
        let mut joints = SMatrix::<T, 3, N>::zeros();
        let rotation = self.base_rotation * (T::one() / total);
        for j in 0..N {
            let (v, _) = self.column(&rotation, j, &self.subtree_lever(j));
            joints.set_column(j, &v);
        }
        ComJacobian { base, joints }
    }

    /// The gravity vector `G(q)` of kim2021 eq. 5: the generalised force
    /// that holds the body still against gravity, `G = −J_Mᵀ M g⃗` with
    /// `g⃗ = (0, 0, −g)`.
    pub fn gravity(&self, env: &Environment<T>) -> GeneralizedForce<T, N> {
        let weight = Vector3::z() * (self.model.total_mass() * env.gravity());
        let mut g = GeneralizedForce::zero();
        g.base.fixed_rows_mut::<3>(0).copy_from(&weight);
        let arm = self.com_arm;
        g.base.fixed_rows_mut::<3>(3).copy_from(&arm.cross(&weight));
        // Joint j: g times the world z of R0 (a_j × (S_j − M_j o_j)).
        let scaled = self.base_rotation * env.gravity();
        for j in 0..N {
            g.joints[j] = self.column(&scaled, j, &self.subtree_lever(j)).0.z;
        }
        g
    }

    /// Adds `k Jᵀ w` to `out`, for the wrench `w` acting on `link` at the
    /// world point `p`: base `[f; m + (p − x0) × f]`, joint `j` on the chain
    /// `a_j · (m + (p − o_j) × f)`.
    pub fn add_wrench(
        &self,
        out: &mut GeneralizedForce<T, N>,
        link: LinkId,
        p: &Vector3<T>,
        w: &Wrench<T>,
        k: T,
    ) -> Option<()> {
        if let LinkId::Joint(i) = link {
            self.rotation.get(i)?;
        }
        let (f, m) = (w.force * k, w.moment * k);
        let base_moment = m + (p - self.base_position).cross(&f);
        for r in 0..3 {
            out.base[r] += f[r];
            out.base[3 + r] += base_moment[r];
        }
        let (f0, m0, p0) = (
            self.vector_in_base(&f),
            self.vector_in_base(&m),
            self.point_to_base(p),
        );
        for j in self.model.chain(link) {
            out.joints[j] += self.torque(j, &(p0 - self.origin[j]), &f0, &m0);
        }
        Some(())
    }

    /// The joint torques of peternel2021 eq. 6, `τ = Jᵀ(q) f + g(q)`: gravity
    /// plus the torques that produce the endpoint force `f` (world axes, the
    /// force the hand on `side` exerts on the environment) at the grip.
    pub fn hand_force_torques(
        &self,
        env: &Environment<T>,
        side: Side,
        f: &Vector3<T>,
    ) -> Result<SVector<T, N>, Error> {
        finite_all(f, Input::HandForce)?;
        let link = self.model.hand(side)?.link;
        let grip = self.hand(side)?;
        let mut out = self.gravity(env);
        self.add_wrench(&mut out, link, &grip, &Wrench::force(*f), T::one())
            .ok_or(Error::MissingHand(side))?;
        Ok(out.joints)
    }

    /// Static joint torques under gravity and the contact wrenches `(link,
    /// point, wrench)` that the environment applies to the body:
    /// `S^T Γ = G(q) − Σ J_iᵀ w_i` (kim2021 eq. 5 with ϑ = ϑ̇ = 0).
    ///
    /// The joint rows are the torques Γ; the base rows are the balance
    /// residual, zero when the contact wrenches hold the body in equilibrium.
    /// `None` if a contact names a link the model does not have.
    pub fn static_torques(
        &self,
        env: &Environment<T>,
        contacts: &[(LinkId, Vector3<T>, Wrench<T>)],
    ) -> Option<GeneralizedForce<T, N>> {
        let mut out = self.gravity(env);
        for (link, p, w) in contacts {
            self.add_wrench(&mut out, *link, p, w, -T::one())?;
        }
        Some(out)
    }
}

/// The rotation about y with cosine `c` and sine `s`.
fn rotation_y<T: Real>(c: T, s: T) -> Matrix3<T> {
    Matrix3::new(
        c,
        T::zero(),
        s,
        T::zero(),
        T::one(),
        T::zero(),
        -s,
        T::zero(),
        c,
    )
}

/// `R_y v` for the rotation about y with cosine `c` and sine `s`.
fn rotate_y<T: Real>(c: T, s: T, v: &Vector3<T>) -> Vector3<T> {
    Vector3::new(c * v.x + s * v.z, v.y, c * v.z - s * v.x)
}

/// `R Rot(e_k, θ)` for `s = sin θ`, `c = cos θ`: with `(i, j)` the axes
/// after `k` in cyclic order, column i becomes `c r_i + s r_j`, column j
/// becomes `c r_j − s r_i`, column k is unchanged.
#[inline(always)]
fn rotate_columns<T: Real>(r: &Matrix3<T>, k: usize, s: T, c: T) -> Matrix3<T> {
    let (r0, r1, r2) = (r.column(0), r.column(1), r.column(2));
    let columns = match k {
        0 => [r0.into_owned(), r1 * c + r2 * s, r2 * c - r1 * s],
        1 => [r0 * c - r2 * s, r1.into_owned(), r2 * c + r0 * s],
        _ => [r0 * c + r1 * s, r1 * c - r0 * s, r2.into_owned()],
    };
    Matrix3::from_columns(&columns)
}

/// Rotation about the unit vector `u` by the angle whose sine and cosine are
/// `s` and `c` (Rodrigues' formula).
fn rotation_about<T: Real>(u: &Vector3<T>, s: T, c: T) -> Matrix3<T> {
    let t = T::one() - c;
    let (x, y, z) = (u.x, u.y, u.z);
    Matrix3::new(
        t * x * x + c,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        t * y * y + c,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        t * z * z + c,
    )
}
