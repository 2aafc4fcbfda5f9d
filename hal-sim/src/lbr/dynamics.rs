//! The simulated arm: the first-order position model and the torque-mode
//! rigid-body dynamics of the module docs ([`super`]), and the torques it
//! reports.

use ergo_fri::Joints;
use nalgebra::{SMatrix, SVector, Vector3};

use super::config::{LbrConfig, STANDARD_GRAVITY};

/// The arm's state and what acts on it.
#[derive(Debug, Clone)]
pub(super) struct Arm {
    /// Joint positions (rad).
    pub(super) q: Joints,
    /// Joint velocities (rad/s).
    pub(super) qd: Joints,
    /// Position the controller commands to its joints (rad), clamped to
    /// the joint limits.
    pub(super) q_cmd: Joints,
    /// Additional torque applied (the client's, clamped to the limits), N·m.
    pub(super) torque: Joints,
    /// `Jᵀ w_ext` at the end of the last cycle, N·m.
    pub(super) external_torque: Joints,
    /// The external wrench at the TCP, base axes (N, N·m); finite.
    pub(super) wrench: [f64; 6],
}

impl Arm {
    /// At rest at `start`, nothing acting.
    pub(super) fn new(start: Joints) -> Self {
        Self {
            q: start,
            qd: [0.0; 7],
            q_cmd: start,
            torque: [0.0; 7],
            external_torque: [0.0; 7],
            wrench: [0.0; 6],
        }
    }

    /// One cycle: the position `target` and the client's `torque` clamped
    /// to the limits, then the torque-mode dynamics (`torque_control`) or
    /// the position model, then the external torque at the new pose.
    pub(super) fn cycle(
        &mut self,
        cfg: &LbrConfig,
        target: &Joints,
        torque: &Joints,
        torque_control: bool,
    ) {
        let (lo, hi) = (cfg.robot.q_min, cfg.robot.q_max);
        self.q_cmd = core::array::from_fn(|i| target[i].clamp(lo[i], hi[i]));
        let max = cfg.robot.torque_max;
        self.torque = core::array::from_fn(|i| torque[i].clamp(-max[i], max[i]));
        if torque_control {
            self.integrate_dynamics(cfg);
        } else {
            self.follow_position(cfg);
        }
        self.external_torque = self.joint_torque_of_wrench(cfg).into();
    }

    /// The first-order position model over one cycle.
    fn follow_position(&mut self, cfg: &LbrConfig) {
        let dt = cfg.dt();
        let alpha = 1.0 - (-dt / cfg.time_constant_s).exp();
        for i in 0..7 {
            let step = (self.q_cmd[i] - self.q[i]) * alpha;
            self.q[i] += step;
            self.qd[i] = step / dt;
        }
    }

    /// The torque-mode dynamics over one cycle (module docs). If the model
    /// fails (it cannot for finite joint angles) the arm stops.
    fn integrate_dynamics(&mut self, cfg: &LbrConfig) {
        let h = cfg.dt() / f64::from(cfg.substeps);
        let tau = SVector::from(self.torque);
        for _ in 0..cfg.substeps {
            let Some(qd) = self.dynamics_step(cfg, &tau, h) else {
                self.qd = [0.0; 7];
                return;
            };
            let (lo, hi) = (cfg.robot.q_min, cfg.robot.q_max);
            for i in 0..7 {
                self.q[i] += h * qd[i];
                self.qd[i] = qd[i];
                if self.q[i] <= lo[i] || self.q[i] >= hi[i] {
                    self.q[i] = self.q[i].clamp(lo[i], hi[i]);
                    self.qd[i] = 0.0;
                }
            }
        }
    }

    /// `q̇⁺` of one semi-implicit Euler step of length `h`.
    fn dynamics_step(
        &self,
        cfg: &LbrConfig,
        tau: &SVector<f64, 7>,
        h: f64,
    ) -> Option<SVector<f64, 7>> {
        let robot = &cfg.robot;
        let (q, qd) = (SVector::from(self.q), SVector::from(self.qd));
        let m = robot.mass_matrix(&q).ok()?;
        let c = robot.coriolis_torques(&q, &qd).ok()?;
        let ext = self.joint_torque_of_wrench(cfg);
        let a = m + SMatrix::<f64, 7, 7>::identity() * (h * cfg.friction);
        let rhs = m * qd + (tau + ext - c) * h;
        ergo_core::math::Cholesky::new(&a).map(|c| c.solve(&rhs))
    }

    /// `Jᵀ w_ext` at the current joint angles.
    fn joint_torque_of_wrench(&self, cfg: &LbrConfig) -> SVector<f64, 7> {
        let w = nalgebra::Vector6::from(self.wrench);
        let j = cfg.robot.jacobian(&SVector::from(self.q));
        j.map(|j| j.transpose() * w).unwrap_or_default()
    }

    /// The measured torque `τ_cmd + g(q) + τ_ext` (module docs).
    pub(super) fn measured_torque(&self, cfg: &LbrConfig) -> Joints {
        let g = Vector3::new(0.0, 0.0, -STANDARD_GRAVITY);
        let gravity = cfg
            .robot
            .gravity_torques(&SVector::from(self.q), &g)
            .unwrap_or_default();
        core::array::from_fn(|i| self.torque[i] + gravity[i] + self.external_torque[i])
    }
}
