//! Kinematics and rigid-body dynamics of the KUKA LBR iiwa 14 R820, and its
//! damped-least-squares inverse kinematics.
//!
//! kim2019 drives this arm in torque mode with a Cartesian impedance
//! controller (eq. 8-10) that needs the TCP pose, the geometric Jacobian `J`
//! and the joint-space inertia `M(q)`; the simulated LBR (`hal-sim`) needs
//! `M(q)`, `C(q, q̇) q̇` and the gravity torques to integrate
//! `M q̈ + C q̇ + g = τ`.
//!
//! # The model
//!
//! Seven revolute joints, each turning about the `z` axis of its own frame.
//! Joint `i`'s frame sits at a fixed placement `X_i` (translation, then
//! URDF roll-pitch-yaw rotation) in the frame of link `i − 1` (link 0 is the
//! base), so the pose of link `i` is `T_i = T_{i−1} X_i Rz(q_i)`; the flange
//! is 0.045 m along `z` of link 7, and the TCP is the flange composed with
//! the tool's `flange_to_tcp`.
//!
//! - Geometry: the placements of the iiwa_stack description
//!   (IFL-CAMP/iiwa_stack, `iiwa_description/urdf/iiwa14.xacro`), which
//!   reproduce KUKA's published dimensions of the LBR iiwa 14 R820 (KUKA
//!   *LBR iiwa* specification): shoulder height d1 = 0.1575 + 0.2025 =
//!   0.36 m, upper arm d3 = 0.2045 + 0.2155 = 0.42 m, forearm d5 = 0.1845 +
//!   0.2155 = 0.40 m, wrist to flange d7 = 0.081 + 0.045 = 0.126 m, with
//!   alternating ±π/2 twists between consecutive axes.
//! - Inertial parameters: the masses, centres of mass and (diagonal, about
//!   the CoM, link axes) inertias of the same file, in kg, m and kg·m².
//!   They are approximate CAD values, not an identified set; the LBR's own
//!   controller uses KUKA's undisclosed model.
//! - Limits: KUKA's specification of the LBR iiwa 14 R820 (as in the FRI
//!   adapter's `Config::lbr_iiwa_14`): axis ranges ±170°, ±120°, ±170°,
//!   ±120°, ±170°, ±120°, ±175°; speeds 85, 85, 100, 75, 130, 135, 135 °/s;
//!   torques 320, 320, 176, 176, 110, 40, 40 N·m.
//! - Payload: a point mass at a CoM given in the flange frame, added to
//!   link 7 (KUKA's load data also carry an inertia tensor; a point mass is
//!   the usual first approximation for small tools).
//!
//! # The algorithms
//!
//! All quantities are computed in base-frame axes from the link poses `T_i`:
//! with `z_i` the axis and `p_i` the origin of joint `i`,
//!
//! - Jacobian at the TCP point `p`: column `i` is `(z_i × (p − p_i), z_i)`
//!   (Siciliano et al., *Robotics*, 2009, eq. 3.30).
//! - Mass matrix by the composite-rigid-body algorithm (Featherstone,
//!   *Rigid Body Dynamics Algorithms*, 2008, §6.2): the composite of links
//!   `j..7` is summed from the tip as mass `m`, first moment `h = Σ m_k c_k`
//!   and rotational inertia about the base origin `I_o = Σ (I_k − m_k [c_k]×²)`;
//!   its momentum under the twist `(z_i, p_i × z_i)` of joint `i` is
//!   `p = m (p_i × z_i) + z_i × h`, `L = I_o z_i + h × (p_i × z_i)`, and
//!   `M_ij = M_ji = z_i · L + (p_i × z_i) · p` for `i ≤ j`.
//! - Gravity and Coriolis torques by the recursive Newton–Euler algorithm
//!   (Siciliano et al. 2009, §7.5): outward recursion of angular velocity
//!   and acceleration and of the linear acceleration of every joint origin
//!   and CoM (the base accelerating at `−g`), inward recursion of forces and
//!   moments, `τ_i = z_i · n_i`. With `q̇ = 0` this gives the torques that
//!   hold the arm against gravity (`g(q)` of `M q̈ + C q̇ + g(q) = τ`), with
//!   `g = 0` the Coriolis and centrifugal torques `C(q, q̇) q̇`.
//! - Inverse kinematics as a regularised nonlinear least squares solved by
//!   the generic [`Sqp`] with the joint limits as
//!   bounds: `min ½‖e(q)‖² + ½ k_n λ² ‖q − q_seed‖²` with the pose error
//!   `e` = (position error, rotation vector of `R_target Rᵀ`). Its QP step
//!   with the Gauss–Newton model `JᵀJ + k_n λ² I` and the Levenberg damping
//!   `λ² max(1, max (JᵀJ)ᵢᵢ)` is, away from the limits and for unit
//!   `max(1, …)`, the damped-least-squares step with a null-space pull
//!   (Wampler 1986; Buss, *Introduction to inverse kinematics with Jacobian
//!   transpose, pseudoinverse and damped least squares methods*, 2004, §5)
//!   `Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e + (I − J⁺_λ J) k_n (q_seed − q)`, which
//!   minimises `‖J Δq − e‖² + λ² ‖Δq − k_n (q_seed − q)‖²`; each step is
//!   within `max_step` of `q` (the trust radius) and the limits (the QP's
//!   bounds), and accepted by a backtracking line search on the objective.
//!
//! # Example
//!
//! ```
//! use ergo_core::robot::iiwa::{Iiwa14, IkSettings, IkStatus};
//! use nalgebra::SVector;
//!
//! let robot = Iiwa14::<f64>::new();
//! // Straight up, the flange is 0.36 + 0.42 + 0.40 + 0.126 = 1.306 m high.
//! let up = robot.forward_kinematics(&SVector::zeros())?;
//! assert!((up.translation.z - 1.306).abs() < 1e-12);
//!
//! // Reach a pose of a bent arm from a nearby seed.
//! let q = SVector::<f64, 7>::from([0.3, 0.6, -0.2, -1.2, 0.4, 0.8, 0.1]);
//! let target = robot.forward_kinematics(&q)?;
//! let seed = q.add_scalar(0.1);
//! let ik = robot.inverse_kinematics(&target, &seed, &IkSettings::default())?;
//! assert_eq!(ik.status, IkStatus::Converged);
//! assert!(ik.position_error < 1e-4);
//! # Ok::<(), ergo_core::Error>(())
//! ```

use nalgebra::{
    Isometry3, Matrix3, SMatrix, SVector, Translation3, UnitQuaternion, Vector3, Vector6,
};

use crate::decide::qp;
use crate::decide::sqp::{self, Hessian, Iterate, Nlp, Sqp, Status};
use crate::error::{Error, Input, finite, finite_all, non_negative, positive};
use crate::{Real, real};

/// Number of joints of the LBR iiwa.
pub const JOINTS: usize = 7;

/// Joint placements of the iiwa_stack `iiwa14.xacro`: translation (m) and
/// URDF roll-pitch-yaw (rad, in units of π/2) of joint `i` in link `i − 1`.
const PLACEMENTS: [([f64; 3], [f64; 3]); JOINTS] = [
    ([0.0, 0.0, 0.1575], [0.0, 0.0, 0.0]),
    ([0.0, 0.0, 0.2025], [1.0, 0.0, 2.0]),
    ([0.0, 0.2045, 0.0], [1.0, 0.0, 2.0]),
    ([0.0, 0.0, 0.2155], [1.0, 0.0, 0.0]),
    ([0.0, 0.1845, 0.0], [-1.0, 2.0, 0.0]),
    ([0.0, 0.0, 0.2155], [1.0, 0.0, 0.0]),
    ([0.0, 0.081, 0.0], [-1.0, 2.0, 0.0]),
];

/// Flange offset along `z` of link 7 (iiwa14.xacro `joint_ee`), m.
const FLANGE_Z: f64 = 0.045;

/// Link masses (kg), CoMs (m, link frame) and principal inertias about the
/// CoM (kg·m², link axes) of the iiwa_stack `iiwa14.xacro`.
const INERTIALS: [(f64, [f64; 3], [f64; 3]); JOINTS] = [
    (4.0, [0.0, -0.03, 0.12], [0.1, 0.09, 0.02]),
    (4.0, [0.0003, 0.059, 0.042], [0.05, 0.018, 0.044]),
    (3.0, [0.0, 0.03, 0.13], [0.08, 0.075, 0.01]),
    (2.7, [0.0, 0.067, 0.034], [0.03, 0.01, 0.029]),
    (1.7, [0.0001, 0.021, 0.076], [0.02, 0.018, 0.005]),
    (1.8, [0.0, 0.0006, 0.0004], [0.005, 0.0036, 0.0047]),
    (0.3, [0.0, 0.0, 0.02], [0.001, 0.001, 0.001]),
];

/// KUKA's axis ranges of the LBR iiwa 14 R820, degrees (symmetric).
const RANGE_DEG: [f64; JOINTS] = [170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0];
/// KUKA's maximum axis speeds, °/s.
const SPEED_DEG: [f64; JOINTS] = [85.0, 85.0, 100.0, 75.0, 130.0, 135.0, 135.0];
/// KUKA's maximum axis torques, N·m.
const TORQUE: [f64; JOINTS] = [320.0, 320.0, 176.0, 176.0, 110.0, 40.0, 40.0];

/// A rigid link: its joint's placement and its inertial parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link<T: Real> {
    /// Pose of the joint frame in the parent link's frame at `q_i = 0`.
    pub placement: Isometry3<T>,
    /// Mass (kg).
    pub mass: T,
    /// Centre of mass in the link frame (m).
    pub com: Vector3<T>,
    /// Rotational inertia about the CoM in link axes (kg·m²).
    pub inertia: Matrix3<T>,
}

/// The LBR iiwa 14 R820 with an optional tool (see the [module docs](self)).
///
/// The fields are plain data: [`Iiwa14::new`] and [`Iiwa14::with_tool`]
/// fill them with checked values; the kernels check only their arguments.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Iiwa14<T: Real> {
    /// Lower joint limits (rad).
    pub q_min: SVector<T, JOINTS>,
    /// Upper joint limits (rad).
    pub q_max: SVector<T, JOINTS>,
    /// Maximum joint speeds (rad/s).
    pub velocity_max: SVector<T, JOINTS>,
    /// Maximum joint torques (N·m).
    pub torque_max: SVector<T, JOINTS>,
    /// The seven links, base to flange.
    pub links: [Link<T>; JOINTS],
    /// Pose of the flange in the frame of link 7.
    pub flange: Isometry3<T>,
    /// Pose of the TCP in the flange frame.
    pub flange_to_tcp: Isometry3<T>,
    /// Payload mass (kg), a point mass.
    pub payload_mass: T,
    /// Payload CoM in the flange frame (m).
    pub payload_com_flange: Vector3<T>,
}

impl<T: Real> Default for Iiwa14<T> {
    fn default() -> Self {
        Self::new()
    }
}

/// A link's inertia in base axes: mass, CoM and rotational inertia about it.
struct Body<T: Real> {
    mass: T,
    com: Vector3<T>,
    inertia: Matrix3<T>,
}

impl<T: Real> Iiwa14<T> {
    /// The arm with the published parameters of the module docs, no tool
    /// (TCP at the flange, no payload).
    pub fn new() -> Self {
        let half_pi = real::<T>(core::f64::consts::FRAC_PI_2);
        let links = core::array::from_fn(|i| {
            let (xyz, rpy) = PLACEMENTS[i];
            let (mass, com, inertia) = INERTIALS[i];
            let rpy = rpy.map(|a| real::<T>(a) * half_pi);
            Link {
                placement: Isometry3::from_parts(
                    Translation3::from(vec3(xyz)),
                    UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
                ),
                mass: real(mass),
                com: vec3(com),
                inertia: Matrix3::from_diagonal(&vec3(inertia)),
            }
        });
        let rad = real::<T>(core::f64::consts::PI / 180.0);
        let range = SVector::from(RANGE_DEG.map(|d| real::<T>(d) * rad));
        Self {
            q_min: -range,
            q_max: range,
            velocity_max: SVector::from(SPEED_DEG.map(|d| real::<T>(d) * rad)),
            torque_max: SVector::from(TORQUE.map(real::<T>)),
            links,
            flange: Isometry3::translation(T::zero(), T::zero(), real(FLANGE_Z)),
            flange_to_tcp: Isometry3::identity(),
            payload_mass: T::zero(),
            payload_com_flange: Vector3::zeros(),
        }
    }

    /// The arm with a tool: the TCP at `flange_to_tcp` and a point-mass
    /// payload of `payload_mass` at `payload_com_flange`, both in the flange
    /// frame.
    ///
    /// Fails with [`Error::NotFinite`]`(`[`Input::ToolFrame`]`)` for a
    /// non-finite TCP frame ([`Error::OutOfRange`] for a non-unit rotation),
    /// and on a non-finite or negative mass ([`Input::ToolMass`]) or a
    /// non-finite CoM ([`Input::ToolCom`]).
    pub fn with_tool(
        self,
        flange_to_tcp: Isometry3<T>,
        payload_mass: T,
        payload_com_flange: Vector3<T>,
    ) -> Result<Self, Error> {
        finite_all(&flange_to_tcp.translation.vector, Input::ToolFrame)?;
        finite_all(flange_to_tcp.rotation.as_vector(), Input::ToolFrame)?;
        let unit = flange_to_tcp.rotation.as_vector().norm();
        if (unit - T::one()).abs() > real(1e-4) {
            return Err(Error::OutOfRange(Input::ToolFrame));
        }
        non_negative(payload_mass, Input::ToolMass)?;
        finite_all(&payload_com_flange, Input::ToolCom)?;
        Ok(Self {
            flange_to_tcp,
            payload_mass,
            payload_com_flange,
            ..self
        })
    }

    /// Pose of the TCP in the robot base frame.
    ///
    /// Fails with [`Error::NotFinite`]`(`[`Input::JointAngle`]`(i))` on a
    /// non-finite `q[i]`.
    pub fn forward_kinematics(&self, q: &SVector<T, JOINTS>) -> Result<Isometry3<T>, Error> {
        let frames = self.link_poses(q)?;
        Ok(self.tcp(&frames))
    }

    /// The geometric Jacobian at the TCP point: rows `vx vy vz ωx ωy ωz`,
    /// base-frame axes (module docs; Siciliano et al. 2009, eq. 3.30).
    pub fn jacobian(&self, q: &SVector<T, JOINTS>) -> Result<SMatrix<T, 6, JOINTS>, Error> {
        Ok(self.jacobian_of(&self.link_poses(q)?))
    }

    /// The joint-space inertia `M(q)`, payload included, by the
    /// composite-rigid-body algorithm (module docs; Featherstone 2008, §6.2).
    pub fn mass_matrix(&self, q: &SVector<T, JOINTS>) -> Result<SMatrix<T, JOINTS, JOINTS>, Error> {
        let frames = self.link_poses(q)?;
        let mut m = SMatrix::<T, JOINTS, JOINTS>::zeros();
        let (mut mass, mut h, mut i_o) = (T::zero(), Vector3::zeros(), Matrix3::zeros());
        for j in (0..JOINTS).rev() {
            let b = self.body(j, &frames[j]);
            let c = b.com.cross_matrix();
            mass += b.mass;
            h += b.com * b.mass;
            i_o += b.inertia - c * c * b.mass;
            // The momentum of the composite j..7 moved by joint j alone,
            // projected on the twists of the joints i ≤ j.
            let (zj, vj) = twist(&frames[j]);
            let p = vj * mass + zj.cross(&h);
            let l = i_o * zj + h.cross(&vj);
            for (i, f) in frames.iter().enumerate().take(j + 1) {
                let (zi, vi) = twist(f);
                let mij = zi.dot(&l) + vi.dot(&p);
                m[(i, j)] = mij;
                m[(j, i)] = mij;
            }
        }
        Ok(m)
    }

    /// The torques `g(q)` that hold the arm and payload still against the
    /// gravity acceleration `g` (base frame, e.g. `(0, 0, −9.81)`), by the
    /// recursive Newton–Euler algorithm with `q̇ = q̈ = 0` (module docs).
    ///
    /// Fails on a non-finite `q` or [`Input::Gravity`].
    pub fn gravity_torques(
        &self,
        q: &SVector<T, JOINTS>,
        g: &Vector3<T>,
    ) -> Result<SVector<T, JOINTS>, Error> {
        finite_all(g, Input::Gravity)?;
        self.rnea(q, &SVector::zeros(), g)
    }

    /// The Coriolis and centrifugal torques `C(q, q̇) q̇`, by the recursive
    /// Newton–Euler algorithm with `g = 0` and `q̈ = 0` (module docs).
    ///
    /// Fails with [`Error::NotFinite`]`(`[`Input::JointVelocity`]`(i))` on a
    /// non-finite `q̇[i]`.
    pub fn coriolis_torques(
        &self,
        q: &SVector<T, JOINTS>,
        qd: &SVector<T, JOINTS>,
    ) -> Result<SVector<T, JOINTS>, Error> {
        for (i, v) in qd.iter().enumerate() {
            finite(*v, Input::JointVelocity(i))?;
        }
        self.rnea(q, qd, &Vector3::zeros())
    }

    /// The joint angles that put the TCP at `target`, from `seed`: the
    /// damped least squares of the module docs (Buss 2004, §5) as a
    /// regularised least squares for the [`Sqp`], the joint limits its
    /// bounds, the pull toward the seed its regulariser.
    ///
    /// Ends in a status, never a panic: [`IkStatus::Converged`] when both
    /// errors are within tolerance, [`IkStatus::Stalled`] when no step
    /// decreases the objective any more or a step no longer moves the
    /// joints (no joint by more than 10⁻³ √ε rad: an unreachable target, or
    /// a joint limit in the way), [`IkStatus::MaxIterations`] otherwise; the
    /// errors are those at the returned `q` (with `MaxIterations` the
    /// iterate of the lowest objective). Fails on a non-finite or non-unit
    /// target ([`Input::IkTarget`]), a non-finite seed or invalid settings
    /// ([`IkSettings::validate`]).
    ///
    /// **Cost** per iteration: one forward pass and Jacobian of the arm, a
    /// 7-variable QP with bounds only, and one evaluation (forward pass) of
    /// the step, plus one per halving of the line search.
    pub fn inverse_kinematics(
        &self,
        target: &Isometry3<T>,
        seed: &SVector<T, JOINTS>,
        settings: &IkSettings<T>,
    ) -> Result<IkSolution<T>, Error> {
        settings.validate()?;
        finite_all(&target.translation.vector, Input::IkTarget)?;
        finite_all(target.rotation.as_vector(), Input::IkTarget)?;
        if (target.rotation.as_vector().norm() - T::one()).abs() > real(1e-4) {
            return Err(Error::OutOfRange(Input::IkTarget));
        }
        let seed = self.clamp(seed)?;
        let mut problem = Ik::new(self, target, seed, settings);
        let mut sqp = Sqp::new(settings.sqp())?;
        let x0 = problem.evaluate(&seed)?;
        let out = sqp.solve(&mut problem, x0, settings.max_iterations);
        let status = match out.status {
            _ if problem.solved(&out.x) => IkStatus::Converged,
            Status::BudgetExhausted => IkStatus::MaxIterations,
            _ => IkStatus::Stalled,
        };
        let (position_error, orientation_error) = errors(&out.x.error);
        Ok(IkSolution {
            q: out.x.q,
            status,
            iterations: out.info.iterations,
            position_error,
            orientation_error,
        })
    }

    /// The geometric Jacobian at the TCP from the link poses.
    fn jacobian_of(&self, frames: &[Isometry3<T>; JOINTS]) -> SMatrix<T, 6, JOINTS> {
        let p = self.tcp(frames).translation.vector;
        let mut j = SMatrix::<T, 6, JOINTS>::zeros();
        for (i, f) in frames.iter().enumerate() {
            let z = axis(f);
            let v = z.cross(&(p - f.translation.vector));
            j.fixed_view_mut::<3, 1>(0, i).copy_from(&v);
            j.fixed_view_mut::<3, 1>(3, i).copy_from(&z);
        }
        j
    }

    /// `q` clamped into the joint limits; fails on a non-finite entry.
    fn clamp(&self, q: &SVector<T, JOINTS>) -> Result<SVector<T, JOINTS>, Error> {
        check_angles(q)?;
        Ok(q.zip_zip_map(&self.q_min, &self.q_max, |x, lo, hi| x.clamp(lo, hi)))
    }

    /// Poses of the seven link frames in the base frame.
    fn link_poses(&self, q: &SVector<T, JOINTS>) -> Result<[Isometry3<T>; JOINTS], Error> {
        check_angles(q)?;
        let mut pose = Isometry3::identity();
        Ok(core::array::from_fn(|i| {
            let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[i]);
            pose = pose * self.links[i].placement * turn;
            pose
        }))
    }

    /// The TCP pose from the link poses.
    fn tcp(&self, frames: &[Isometry3<T>; JOINTS]) -> Isometry3<T> {
        frames[JOINTS - 1] * self.flange * self.flange_to_tcp
    }

    /// Link `k` in base axes, the payload merged into link 7.
    fn body(&self, k: usize, pose: &Isometry3<T>) -> Body<T> {
        let link = &self.links[k];
        let (mut mass, mut com, mut inertia) = (link.mass, link.com, link.inertia);
        if k == JOINTS - 1 && self.payload_mass > T::zero() {
            let mp = self.payload_mass;
            let rp = self.flange * nalgebra::Point3::from(self.payload_com_flange);
            mass = link.mass + mp;
            com = (link.com * link.mass + rp.coords * mp) / mass;
            let (dl, dp) = (link.com - com, rp.coords - com);
            inertia -= dl.cross_matrix() * dl.cross_matrix() * link.mass
                + dp.cross_matrix() * dp.cross_matrix() * mp;
        }
        let r = pose.rotation.to_rotation_matrix();
        Body {
            mass,
            com: (pose * nalgebra::Point3::from(com)).coords,
            inertia: r.matrix() * inertia * r.matrix().transpose(),
        }
    }

    /// Recursive Newton–Euler with `q̈ = 0`: `C(q, q̇) q̇ + g(q)` for the
    /// gravity acceleration `g` (Siciliano et al. 2009, §7.5).
    fn rnea(
        &self,
        q: &SVector<T, JOINTS>,
        qd: &SVector<T, JOINTS>,
        g: &Vector3<T>,
    ) -> Result<SVector<T, JOINTS>, Error> {
        let frames = self.link_poses(q)?;
        let bodies: [Body<T>; JOINTS] = core::array::from_fn(|k| self.body(k, &frames[k]));
        // Outward: angular velocity and acceleration, origin acceleration.
        let (mut w, mut dw, mut a) = (Vector3::zeros(), Vector3::<T>::zeros(), -g);
        let mut origin = Vector3::zeros();
        let mut force = [Vector3::zeros(); JOINTS];
        let mut moment = [Vector3::zeros(); JOINTS];
        for k in 0..JOINTS {
            let p = frames[k].translation.vector;
            let r = p - origin;
            a += dw.cross(&r) + w.cross(&w.cross(&r));
            let wz = axis(&frames[k]) * qd[k];
            dw += w.cross(&wz);
            w += wz;
            origin = p;
            let b = &bodies[k];
            let rc = b.com - p;
            let ac = a + dw.cross(&rc) + w.cross(&w.cross(&rc));
            force[k] = ac * b.mass;
            moment[k] = b.inertia * dw + w.cross(&(b.inertia * w)) + rc.cross(&force[k]);
        }
        // Inward: forces and moments about each joint origin.
        let mut tau = SVector::zeros();
        let (mut f, mut n) = (Vector3::zeros(), Vector3::zeros());
        let mut child = Vector3::zeros();
        for k in (0..JOINTS).rev() {
            let p = frames[k].translation.vector;
            n = moment[k] + n + (child - p).cross(&f);
            f += force[k];
            child = p;
            tau[k] = axis(&frames[k]).dot(&n);
        }
        Ok(tau)
    }
}

/// The `z` axis of a frame in base axes.
fn axis<T: Real>(f: &Isometry3<T>) -> Vector3<T> {
    f.rotation * Vector3::z()
}

/// The unit twist of a joint at the base origin: `(z_i, p_i × z_i)`.
fn twist<T: Real>(f: &Isometry3<T>) -> (Vector3<T>, Vector3<T>) {
    let z = axis(f);
    (z, f.translation.vector.cross(&z))
}

fn vec3<T: Real>(v: [f64; 3]) -> Vector3<T> {
    Vector3::new(real(v[0]), real(v[1]), real(v[2]))
}

fn check_angles<T: Real>(q: &SVector<T, JOINTS>) -> Result<(), Error> {
    for (i, x) in q.iter().enumerate() {
        finite(*x, Input::JointAngle(i))?;
    }
    Ok(())
}

/// Pose error of `current` toward `target`: position difference and the
/// rotation vector of `R_target R_currentᵀ`, base axes.
fn pose_error<T: Real>(target: &Isometry3<T>, current: &Isometry3<T>) -> Vector6<T> {
    let dp = target.translation.vector - current.translation.vector;
    let dr = (target.rotation * current.rotation.inverse()).scaled_axis();
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

/// The position and orientation errors of a pose error.
fn errors<T: Real>(e: &Vector6<T>) -> (T, T) {
    (e.fixed_rows::<3>(0).norm(), e.fixed_rows::<3>(3).norm())
}

/// The IK of [`Iiwa14::inverse_kinematics`] as a nonlinear program:
/// `f(q) = ½‖e(q)‖² + ½ μ ‖q − q_seed‖²` with `μ = k_n λ²`, no rows, the
/// joint limits as bounds. The link poses of the last evaluation are kept
/// for the Jacobian of the iterate (in the SQP the iterate is the point
/// evaluated last).
struct Ik<'a, T: Real> {
    arm: &'a Iiwa14<T>,
    target: &'a Isometry3<T>,
    seed: SVector<T, JOINTS>,
    /// `μ` of the pull toward the seed.
    pull: T,
    position_tolerance: T,
    orientation_tolerance: T,
    /// The link poses at `at`.
    frames: [Isometry3<T>; JOINTS],
    at: SVector<T, JOINTS>,
    rows: sqp::Rows<T, 0>,
    evaluations: usize,
}

/// One IK evaluation: the joint angles and the pose error there.
#[derive(Clone, Copy, Debug)]
struct IkPoint<T> {
    q: SVector<T, JOINTS>,
    error: Vector6<T>,
    rows: SVector<T, 0>,
}

impl<T: Real> Iterate<T, JOINTS, 0> for IkPoint<T> {
    fn q(&self) -> &SVector<T, JOINTS> {
        &self.q
    }

    fn rows(&self) -> &SVector<T, 0> {
        &self.rows
    }
}

impl<'a, T: Real> Ik<'a, T> {
    fn new(
        arm: &'a Iiwa14<T>,
        target: &'a Isometry3<T>,
        seed: SVector<T, JOINTS>,
        settings: &IkSettings<T>,
    ) -> Self {
        Self {
            arm,
            target,
            seed,
            pull: settings.null_gain * settings.damping * settings.damping,
            position_tolerance: settings.position_tolerance,
            orientation_tolerance: settings.orientation_tolerance,
            frames: [Isometry3::identity(); JOINTS],
            at: SVector::repeat(real(f64::NAN)),
            rows: sqp::Rows::new(),
            evaluations: 0,
        }
    }

    /// The link poses at `q`, recomputed only if `q` was not the last evaluation.
    fn frames_at(&mut self, q: &SVector<T, JOINTS>) -> Result<&[Isometry3<T>; JOINTS], Error> {
        if *q != self.at {
            self.frames = self.arm.link_poses(q)?;
            self.at = *q;
        }
        Ok(&self.frames)
    }
}

impl<T: Real> Nlp<T, JOINTS, 0> for Ik<'_, T> {
    type Point = IkPoint<T>;

    fn evaluate(&mut self, q: &SVector<T, JOINTS>) -> Result<IkPoint<T>, Error> {
        self.evaluations += 1;
        let (arm, target) = (self.arm, self.target);
        let frames = self.frames_at(q)?;
        Ok(IkPoint {
            q: *q,
            error: pose_error(target, &arm.tcp(frames)),
            rows: SVector::zeros(),
        })
    }

    fn objective(&self, x: &IkPoint<T>) -> T {
        let half: T = real(0.5);
        (x.error.norm_squared() + (x.q - self.seed).norm_squared() * self.pull) * half
    }

    /// `∇f = −Jᵀe + μ (q − q_seed)`, the Gauss–Newton model `JᵀJ + μ I`.
    fn linearise(
        &mut self,
        x: &IkPoint<T>,
        hessian: Option<&mut SMatrix<T, JOINTS, JOINTS>>,
    ) -> Result<(SVector<T, JOINTS>, SMatrix<T, 0, JOINTS>), Error> {
        let arm = self.arm;
        let j = arm.jacobian_of(self.frames_at(&x.q)?);
        if let Some(h) = hessian {
            *h = j.tr_mul(&j) + SMatrix::<T, JOINTS, JOINTS>::identity() * self.pull;
        }
        let grad = (x.q - self.seed) * self.pull - j.tr_mul(&x.error);
        Ok((grad, SMatrix::zeros()))
    }

    fn lower(&self) -> &SVector<T, JOINTS> {
        &self.arm.q_min
    }

    fn upper(&self) -> &SVector<T, JOINTS> {
        &self.arm.q_max
    }

    fn rows(&self) -> &sqp::Rows<T, 0> {
        &self.rows
    }

    fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// Both errors within their tolerances.
    fn solved(&self, x: &IkPoint<T>) -> bool {
        let (position, orientation) = errors(&x.error);
        position <= self.position_tolerance && orientation <= self.orientation_tolerance
    }
}

/// Settings of [`Iiwa14::inverse_kinematics`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSettings<T> {
    /// Cap on the steps.
    pub max_iterations: usize,
    /// Damping λ (m, rad) of the damped least squares `J Jᵀ + λ² I`: the
    /// Levenberg damping λ² of the SQP's model; must be positive.
    pub damping: T,
    /// Position tolerance (m).
    pub position_tolerance: T,
    /// Orientation tolerance, the angle of the rotation error (rad).
    pub orientation_tolerance: T,
    /// Largest joint step per iteration (rad).
    pub max_step: T,
    /// Gain `k_n` of the pull toward the seed (0..=1): the regulariser
    /// `½ k_n λ² ‖q − q_seed‖²`, whose step is the null-space pull
    /// `k_n (q_seed − q)` of the damped least squares.
    pub null_gain: T,
}

impl<T: Real> Default for IkSettings<T> {
    /// 100 iterations, λ = 0.01, tolerances 1e-4 m and 1e-3 rad, steps of at
    /// most 0.2 rad, null-space gain 0.05.
    fn default() -> Self {
        Self {
            max_iterations: 100,
            damping: real(0.01),
            position_tolerance: real(1e-4),
            orientation_tolerance: real(1e-3),
            max_step: real(0.2),
            null_gain: real(0.05),
        }
    }
}

impl<T: Real> IkSettings<T> {
    /// Checks the settings: a positive iteration cap, damping, tolerances and
    /// step, and a null-space gain in `0..=1`; fails naming the setting
    /// ([`Input::IkSetting`]).
    pub fn validate(&self) -> Result<(), Error> {
        if self.max_iterations == 0 {
            return Err(Error::NotPositive(Input::IkSetting("max_iterations")));
        }
        positive(self.damping, Input::IkSetting("damping"))?;
        positive(
            self.position_tolerance,
            Input::IkSetting("position_tolerance"),
        )?;
        positive(
            self.orientation_tolerance,
            Input::IkSetting("orientation_tolerance"),
        )?;
        positive(self.max_step, Input::IkSetting("max_step"))?;
        non_negative(self.null_gain, Input::IkSetting("null_gain"))?;
        if self.null_gain > T::one() {
            return Err(Error::OutOfRange(Input::IkSetting("null_gain")));
        }
        Ok(())
    }

    /// The SQP settings: the Gauss–Newton model at every iterate with the
    /// Levenberg damping λ², trust radius `max_step`, converged (stalled,
    /// unless within the tolerances) on a step below 10⁻³ √ε; no rows, so
    /// the row tolerance is ε. The predicted decrease `‖e‖²` of a step is
    /// compared with ε² only: `f` vanishes at the solution, and a relative
    /// test would stop an f32 IK above its position tolerance.
    fn sqp(&self) -> sqp::Settings<T> {
        let eps = T::default_epsilon();
        sqp::Settings {
            step_tolerance: eps.sqrt() * real(1e-3),
            optimality_tolerance: eps * eps,
            feasibility_tolerance: eps,
            trust_radius: self.max_step,
            damping: self.damping * self.damping,
            max_backtracks: BACKTRACKS,
            max_penalty: T::one(),
            hessian: Hessian::Model,
            qp: qp::Settings::default(),
        }
    }
}

/// Halvings of an IK step before the iteration stalls.
const BACKTRACKS: usize = 8;

/// How [`Iiwa14::inverse_kinematics`] ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[must_use]
pub enum IkStatus {
    /// Both errors are within tolerance.
    Converged,
    /// The iteration cap was reached.
    MaxIterations,
    /// A step no longer moved the joints.
    Stalled,
}

/// The result of [`Iiwa14::inverse_kinematics`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSolution<T> {
    /// The joint angles reached, within the limits.
    pub q: SVector<T, JOINTS>,
    /// How the iteration ended.
    pub status: IkStatus,
    /// Steps taken.
    pub iterations: usize,
    /// Position error at `q` (m).
    pub position_error: T,
    /// Orientation error at `q` (rad).
    pub orientation_error: T,
}
