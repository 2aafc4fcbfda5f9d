//! Forward kinematics, Jacobians, centre of mass and static joint torques.
//!
//! One pass over the tree ([`Kinematics::compute`]) computes every link pose,
//! every joint axis in the world frame and the mass moments of every subtree;
//! everything else (frames, Jacobians, CoM, CoM Jacobian, gravity and static
//! torques) is read off that pass without revisiting the trigonometry.
//!
//! Generalised coordinates are `q = [x0, θ0, q_h]` (kim2021 §2.2); their
//! velocities are `[ẋ0, ω0, q̇_h]` with the base linear velocity `ẋ0` and
//! angular velocity `ω0` both in world axes. Jacobians therefore have a 6×6
//! base block and a 6×N joint block; their rows are `vx vy vz ωx ωy ωz` of
//! the point, world-aligned. A generalised force is the dual: a base force
//! and moment about `x0` (world axes), and a torque per joint.
//!
//! ```
//! use ergo_core::anthropometry::{Anthropometry, Sex};
//! use ergo_core::environment::Environment;
//! use ergo_core::kinematics::{Kinematics, Posture};
//! use ergo_core::model::Side;
//! use ergo_core::presets::whole_body;
//!
//! let a = Anthropometry::<f32>::de_leva(Sex::Female, 62.0, 1.65)?;
//! let model = whole_body::model(&a)?;
//! let kin = Kinematics::compute(&model, &Posture::zero())?;
//! let j = kin.hand_jacobian(Side::Left)?; // 6 × (6 + 23), world-aligned
//! assert_eq!(j.joints.ncols(), 23);
//! // In the symmetric neutral pose gravity does not bend the lumbar joint.
//! let g = kin.gravity(&Environment::default());
//! assert!(g.joints[whole_body::LUMBAR].abs() < 1e-4);
//! # Ok::<(), ergo_core::Error>(())
//! ```

use nalgebra::{Matrix3, Matrix6, SMatrix, SVector, UnitQuaternion, Vector3};

use crate::Real;
use crate::environment::Environment;
use crate::error::{Error, Input, finite_all};
use crate::model::{BodyModel, LinkId, Side};
use crate::real::real;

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

    /// Checks that every number is finite and the quaternion has unit norm
    /// (within 1e-3, so that an `f32` quaternion read off a sensor passes).
    pub fn validate(&self) -> Result<(), Error> {
        finite_all(&self.position, Input::BasePosition)?;
        let quat = self.orientation.as_ref().coords;
        finite_all(&quat, Input::BaseOrientation)?;
        if (quat.norm() - T::one()).abs() > real(1e-3) {
            return Err(Error::OutOfRange(Input::BaseOrientation));
        }
        for (i, q) in self.q.iter().enumerate() {
            if !q.is_finite() {
                return Err(Error::NotFinite(Input::JointAngle(i)));
            }
        }
        Ok(())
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
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jacobian<T, const N: usize> {
    /// Columns for the base velocity `[ẋ0, ω0]`.
    pub base: Matrix6<T>,
    /// Columns for the joint velocities `q̇_h`.
    pub joints: SMatrix<T, 6, N>,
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
#[derive(Clone, Copy, Debug)]
pub struct Kinematics<'m, T, const N: usize> {
    model: &'m BodyModel<T, N>,
    base_rotation: Matrix3<T>,
    base_position: Vector3<T>,
    rotation: [Matrix3<T>; N],
    origin: [Vector3<T>; N],
    axis: [Vector3<T>; N],
    /// Σ m_k c_k over the subtree moved by each joint (world).
    moment: [Vector3<T>; N],
    com: Vector3<T>,
}

impl<'m, T: Real, const N: usize> Kinematics<'m, T, N> {
    /// The forward pass: every link pose and subtree mass moment.
    ///
    /// `R_i = R_parent Rot(u_i, q_i)`, `o_i = o_parent + R_parent d_i`, and the
    /// whole-body CoM `C_M = Σ m_k c_k / M`.
    pub fn compute(model: &'m BodyModel<T, N>, posture: &Posture<T, N>) -> Result<Self, Error> {
        posture.validate()?;
        let mut orientation = posture.orientation;
        orientation.renormalize();
        let base_rotation = *orientation.to_rotation_matrix().matrix();
        let base_position = posture.position;
        let mut rotation = [Matrix3::identity(); N];
        let mut origin = [Vector3::zeros(); N];
        let mut axis = [Vector3::zeros(); N];
        let mut moment = [Vector3::zeros(); N];
        for (i, joint) in model.joints().iter().enumerate() {
            let (rp, op) = match joint.parent {
                LinkId::Base => (base_rotation, base_position),
                LinkId::Joint(p) => (rotation[p], origin[p]),
            };
            origin[i] = op + rp * joint.origin;
            axis[i] = rp * joint.axis;
            rotation[i] = rp * rotation_about(&joint.axis, posture.q[i]);
            let link = &model.links()[i];
            moment[i] = (origin[i] + rotation[i] * link.com) * link.mass;
        }
        let base = model.base();
        let mut total = (base_position + base_rotation * base.com) * base.mass;
        for i in (0..N).rev() {
            match model.joints()[i].parent {
                LinkId::Joint(p) => {
                    let m = moment[i];
                    moment[p] += m;
                }
                LinkId::Base => total += moment[i],
            }
        }
        Ok(Self {
            model,
            base_rotation,
            base_position,
            rotation,
            origin,
            axis,
            moment,
            com: total / model.total_mass(),
        })
    }

    /// The model this state belongs to.
    pub fn model(&self) -> &'m BodyModel<T, N> {
        self.model
    }

    /// Position `x0` of the base.
    pub fn base_position(&self) -> Vector3<T> {
        self.base_position
    }

    /// Orientation (rotation matrix, link to world) of a link.
    pub fn rotation(&self, link: LinkId) -> Option<Matrix3<T>> {
        match link {
            LinkId::Base => Some(self.base_rotation),
            LinkId::Joint(i) => self.rotation.get(i).copied(),
        }
    }

    /// World position of a link frame's origin (the joint centre).
    pub fn origin(&self, link: LinkId) -> Option<Vector3<T>> {
        match link {
            LinkId::Base => Some(self.base_position),
            LinkId::Joint(i) => self.origin.get(i).copied(),
        }
    }

    /// World direction of joint `i`'s axis.
    pub fn axis(&self, i: usize) -> Option<Vector3<T>> {
        self.axis.get(i).copied()
    }

    /// World position of a point given in a link frame.
    pub fn point(&self, link: LinkId, local: &Vector3<T>) -> Option<Vector3<T>> {
        Some(self.origin(link)? + self.rotation(link)? * local)
    }

    /// World position of the grip point of the hand on `side`.
    pub fn hand(&self, side: Side) -> Result<Vector3<T>, Error> {
        let hand = self.model.hand(side)?;
        self.point(hand.link, &hand.grip)
            .ok_or(Error::MissingHand(side))
    }

    /// World positions of the heel and toe points of the foot on `side`.
    pub fn heel_toe(&self, side: Side) -> Result<(Vector3<T>, Vector3<T>), Error> {
        let foot = self.model.foot(side)?;
        let at = |p| self.point(foot.link, p).ok_or(Error::MissingFoot(side));
        Ok((at(&foot.heel)?, at(&foot.toe)?))
    }

    /// Whole-body centre of mass `C_M` (world).
    pub fn com(&self) -> Vector3<T> {
        self.com
    }

    /// The geometric Jacobian of the world point `p` moving with `link`.
    ///
    /// Column of joint `j` on the link's chain: `[a_j × (p − o_j); a_j]`;
    /// base block `[[I, −[p − x0]×], [0, I]]`.
    pub fn jacobian(&self, link: LinkId, p: &Vector3<T>) -> Option<Jacobian<T, N>> {
        self.rotation(link)?;
        let mut base = Matrix6::identity();
        base.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-(p - self.base_position).cross_matrix()));
        let mut joints = SMatrix::<T, 6, N>::zeros();
        for j in self.model.chain(link) {
            let a = self.axis[j];
            let v = a.cross(&(p - self.origin[j]));
            joints.fixed_view_mut::<3, 1>(0, j).copy_from(&v);
            joints.fixed_view_mut::<3, 1>(3, j).copy_from(&a);
        }
        Some(Jacobian { base, joints })
    }

    /// The Jacobian of the grip point of the hand on `side`.
    pub fn hand_jacobian(&self, side: Side) -> Result<Jacobian<T, N>, Error> {
        let link = self.model.hand(side)?.link;
        let p = self.hand(side)?;
        self.jacobian(link, &p).ok_or(Error::MissingHand(side))
    }

    /// The Jacobian of the whole-body CoM.
    ///
    /// Column of joint `j`: `a_j × (S_j − M_j o_j) / M`, with `M_j` the mass
    /// and `S_j = Σ m_k c_k` the mass moment of the subtree moved by `j`.
    pub fn com_jacobian(&self) -> ComJacobian<T, N> {
        let total = self.model.total_mass();
        let mut base = SMatrix::<T, 3, 6>::zeros();
        base.fixed_view_mut::<3, 3>(0, 0).fill_with_identity();
        base.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-(self.com - self.base_position).cross_matrix()));
        let mut joints = SMatrix::<T, 3, N>::zeros();
        for j in 0..N {
            let lever = self.moment[j] - self.origin[j] * self.model.subtree_mass(j);
            joints.set_column(j, &(self.axis[j].cross(&lever) / total));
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
        let arm = self.com - self.base_position;
        g.base.fixed_rows_mut::<3>(3).copy_from(&arm.cross(&weight));
        for j in 0..N {
            let lever = self.moment[j] - self.origin[j] * self.model.subtree_mass(j);
            g.joints[j] = self.axis[j].cross(&lever).z * env.gravity();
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
        self.rotation(link)?;
        let (f, m) = (w.force * k, w.moment * k);
        let base_moment = m + (p - self.base_position).cross(&f);
        for r in 0..3 {
            out.base[r] += f[r];
            out.base[3 + r] += base_moment[r];
        }
        for j in self.model.chain(link) {
            out.joints[j] += self.axis[j].dot(&(m + (p - self.origin[j]).cross(&f)));
        }
        Some(())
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

/// Rotation by `angle` about the unit vector `u` (Rodrigues' formula).
fn rotation_about<T: Real>(u: &Vector3<T>, angle: T) -> Matrix3<T> {
    let (s, c) = angle.sin_cos();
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
