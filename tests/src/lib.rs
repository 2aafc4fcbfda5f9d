//! Shared helpers of ergo's integration tests: the reference subject, the
//! oracle data loaders and tolerance checks.

pub mod subject {
    //! The reference subject of every oracle file: the polishing study's
    //! mean subject (kim2021 §4), a 75 kg, 1.80 m male.

    use ergo_core::Error;
    use ergo_core::body::Side;
    use ergo_core::body::anthropometry::{Anthropometry, Sex};
    use ergo_core::body::model::BodyModel;
    use ergo_core::body::presets::{arm, sagittal, whole_body};

    /// Body mass (kg).
    pub const MASS: f64 = 75.0;
    /// Stature (m).
    pub const STATURE: f64 = 1.80;

    /// The subject's anthropometry in scalar `T`.
    pub fn anthropometry<T: ergo_core::Real>() -> Result<Anthropometry<T>, Error> {
        Anthropometry::de_leva(Sex::Male, ergo_core::real(MASS), ergo_core::real(STATURE))
    }

    /// The sagittal preset, right hand.
    pub fn sagittal<T: ergo_core::Real>() -> Result<BodyModel<T, { sagittal::JOINTS }>, Error> {
        sagittal::model(&anthropometry()?, Side::Right)
    }

    /// The right arm preset.
    pub fn arm<T: ergo_core::Real>() -> Result<BodyModel<T, { arm::JOINTS }>, Error> {
        arm::model(&anthropometry()?, Side::Right)
    }

    /// The whole-body preset.
    pub fn whole_body<T: ergo_core::Real>() -> Result<BodyModel<T, { whole_body::JOINTS }>, Error> {
        whole_body::model(&anthropometry()?)
    }
}

pub mod oracle {
    //! Loaders for the oracle files in `tests/data/` and tolerance checks.

    use std::path::PathBuf;

    use ergo_core::Real;
    use ergo_core::body::kinematics::Posture;
    use nalgebra::{Quaternion, SVector, UnitQuaternion, Vector3};
    use serde::Deserialize;

    /// Path of a file under `tests/data/`.
    pub fn data_path(rel: &str) -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("data")
            .join(rel)
    }

    /// Reads and parses a JSON oracle file under `tests/data/`.
    pub fn load<T: serde::de::DeserializeOwned>(rel: &str) -> T {
        let path = data_path(rel);
        let text = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
        serde_json::from_str(&text)
            .unwrap_or_else(|e| panic!("cannot parse {}: {e}", path.display()))
    }

    /// `tests/data/pinocchio/<preset>.json`, written by `tests/refgen/pinocchio_ref.py`.
    #[derive(Debug, Deserialize)]
    pub struct PinocchioFile {
        /// Pinocchio version that produced the file.
        pub pinocchio: String,
        /// Gravity magnitude used.
        pub gravity: f64,
        /// One entry per random posture.
        pub postures: Vec<PinocchioPosture>,
    }

    /// A hand wrench in world axes at a grip point.
    #[derive(Debug, Clone, Deserialize)]
    pub struct HandWrench {
        /// "left" or "right".
        pub side: String,
        /// Force (N).
        pub force: [f64; 3],
        /// Moment (N·m).
        pub moment: [f64; 3],
    }

    /// A tool held in one hand and shared between the hands by η.
    #[derive(Debug, Clone, Deserialize)]
    pub struct ToolSpec {
        /// The hand whose frame holds the tool's CoM.
        pub hand: String,
        /// Mass (kg).
        pub mass: f64,
        /// CoM in the hand frame.
        pub com: [f64; 3],
        /// η for left and right.
        pub eta: [f64; 2],
    }

    /// The hand loads of one overloading case.
    #[derive(Debug, Clone, Deserialize)]
    pub struct LoadSpec {
        /// A tool, if any.
        pub tool: Option<ToolSpec>,
        /// Interaction wrenches.
        #[serde(default)]
        pub wrenches: Vec<HandWrench>,
    }

    /// Joint torques of the foot-rooted chain.
    #[derive(Debug, Clone, Deserialize)]
    pub struct SingleSupport {
        /// Γ_wo.
        pub without: Vec<f64>,
        /// Γ_wt.
        pub with: Vec<f64>,
        /// ΔΓ = Γ_wt − Γ_wo.
        pub delta: Vec<f64>,
    }

    /// One overloading case: loads and the single-support references per foot.
    #[derive(Debug, Clone, Deserialize)]
    pub struct OverloadingCase {
        /// The hand loads.
        pub load: LoadSpec,
        /// By stance foot ("left"/"right").
        pub single_support: std::collections::BTreeMap<String, SingleSupport>,
    }

    /// The reference quantities of one posture.
    #[derive(Debug, Deserialize)]
    pub struct PinocchioPosture {
        /// x0.
        pub position: [f64; 3],
        /// θ0 as (x, y, z, w).
        pub quaternion: [f64; 4],
        /// Joint angles.
        pub q: Vec<f64>,
        /// World joint centres.
        pub joint_origins: Vec<[f64; 3]>,
        /// World link rotations, row-major.
        pub joint_rotations: Vec<[f64; 9]>,
        /// Contact frames by name (hand_right, heel_left, …).
        pub frames: std::collections::BTreeMap<String, [f64; 3]>,
        /// Their Jacobians, 6 × (6 + N).
        pub jacobians: std::collections::BTreeMap<String, Vec<Vec<f64>>>,
        /// Whole-body CoM.
        pub com: [f64; 3],
        /// CoM Jacobian, 3 × (6 + N).
        pub com_jacobian: Vec<Vec<f64>>,
        /// G(q), 6 + N.
        pub gravity: Vec<f64>,
        /// The hand wrench of `static_torques`.
        pub hand_wrench: HandWrench,
        /// G − J_handᵀ w, 6 + N.
        pub static_torques: Vec<f64>,
        /// Overloading cases.
        pub overloading: Vec<OverloadingCase>,
    }

    impl PinocchioPosture {
        /// The posture in scalar `T`.
        pub fn posture<T: Real, const N: usize>(&self) -> Posture<T, N> {
            assert_eq!(
                self.q.len(),
                N,
                "posture has {} joints, model {N}",
                self.q.len()
            );
            let [x, y, z, w] = self.quaternion.map(ergo_core::real::<T>);
            Posture {
                position: vec3(&self.position),
                orientation: UnitQuaternion::new_unchecked(Quaternion::new(w, x, y, z)),
                q: SVector::from_iterator(self.q.iter().map(|&v| ergo_core::real(v))),
            }
        }
    }

    /// The side named "left" or "right" in an oracle file.
    pub fn side(name: &str) -> ergo_core::body::Side {
        match name {
            "left" => ergo_core::body::Side::Left,
            "right" => ergo_core::body::Side::Right,
            other => panic!("unknown side {other}"),
        }
    }

    /// A `Vector3<T>` from three `f64`.
    pub fn vec3<T: Real>(v: &[f64; 3]) -> Vector3<T> {
        Vector3::new(
            ergo_core::real(v[0]),
            ergo_core::real(v[1]),
            ergo_core::real(v[2]),
        )
    }

    /// Converts a scalar to `f64` for comparisons.
    pub fn f64_of<T: Real>(x: T) -> f64 {
        nalgebra::try_convert::<T, f64>(x).unwrap_or(f64::NAN)
    }

    /// Compares `got` with `want` norm-wise: `max |got − want| ≤ tol · max(1, max |want|)`.
    ///
    /// Panics with the quantity's name and the worst entry.
    pub fn assert_close(what: &str, got: &[f64], want: &[f64], tol: f64) {
        assert_eq!(
            got.len(),
            want.len(),
            "{what}: length {} vs {}",
            got.len(),
            want.len()
        );
        let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        let (worst, i) = got
            .iter()
            .zip(want)
            .enumerate()
            .map(|(i, (g, w))| ((g - w).abs(), i))
            .fold(
                (0.0, 0),
                |a, b| if b.0 > a.0 || b.0.is_nan() { b } else { a },
            );
        assert!(
            worst <= tol * scale,
            "{what}: entry {i} is {} vs {} (error {worst:.3e}, allowed {:.3e})",
            got[i],
            want[i],
            tol * scale
        );
    }
}

pub mod qp {
    //! QP problems by value and KKT checks of their solutions.

    use ergo_core::Real;
    use ergo_core::decide::qp::{Constraint, QpSolver, Settings};
    use nalgebra::{SMatrix, SVector};

    /// `min ½ xᵀ H x + fᵀ x` s.t. `lower ≤ x ≤ upper`, `row_lower ≤ A x ≤
    /// row_upper`, by value, so that tests can build, edit and rescale it.
    #[derive(Clone, Copy, Debug)]
    pub struct Problem<const N: usize, const M: usize> {
        /// Hessian.
        pub h: SMatrix<f64, N, N>,
        /// Linear term.
        pub f: SVector<f64, N>,
        /// Lower bounds of `x`.
        pub lower: SVector<f64, N>,
        /// Upper bounds of `x`.
        pub upper: SVector<f64, N>,
        /// Rows.
        pub a: SMatrix<f64, M, N>,
        /// Lower bounds of `A x`.
        pub row_lower: SVector<f64, M>,
        /// Upper bounds of `A x`.
        pub row_upper: SVector<f64, M>,
    }

    impl<const N: usize, const M: usize> Problem<N, M> {
        /// The solver of this problem with `settings`.
        pub fn solver(&self, settings: Settings<f64>) -> QpSolver<f64, N, M> {
            QpSolver::new(
                &self.h,
                &self.f,
                &self.lower,
                &self.upper,
                &self.a,
                &self.row_lower,
                &self.row_upper,
                settings,
            )
            .expect("valid problem")
        }

        /// [`assert_kkt`] of `qp`'s solution on this problem.
        pub fn assert_kkt(&self, qp: &QpSolver<f64, N, M>, tol: f64) {
            assert_kkt(
                qp,
                &self.h,
                &self.f,
                &self.lower,
                &self.upper,
                &self.a,
                &self.row_lower,
                &self.row_upper,
                tol,
            );
        }
    }

    /// Asserts the KKT conditions of the solver's solution to `tol` (scaled
    /// by the data): stationarity `H x + f + Σ λ a = 0`, primal feasibility,
    /// multipliers of the right sign, complementarity (a constraint with a
    /// non-zero multiplier is tight on the side of its sign).
    #[allow(clippy::too_many_arguments)]
    pub fn assert_kkt<T: Real, const N: usize, const M: usize>(
        qp: &QpSolver<T, N, M>,
        h: &SMatrix<T, N, N>,
        f: &SVector<T, N>,
        lower: &SVector<T, N>,
        upper: &SVector<T, N>,
        a: &SMatrix<T, M, N>,
        bl: &SVector<T, M>,
        bu: &SVector<T, M>,
        tol: f64,
    ) {
        let x = qp.solution();
        let scale = |v: T| crate::oracle::f64_of(v).abs().max(1.0);
        let mut g = h * x + f;
        for (c, l) in qp.multipliers() {
            let (value, lo, hi, row) = match c {
                Constraint::Bound(i) => (
                    x[i],
                    lower[i],
                    upper[i],
                    SVector::<T, N>::from_fn(|k, _| if k == i { T::one() } else { T::zero() }),
                ),
                Constraint::Row(i) => ((a.row(i) * x)[0], bl[i], bu[i], a.row(i).transpose()),
            };
            g += row * l;
            let l = crate::oracle::f64_of(l);
            let (value, lo, hi) = (
                crate::oracle::f64_of(value),
                crate::oracle::f64_of(lo),
                crate::oracle::f64_of(hi),
            );
            if l > tol {
                assert!(
                    (value - hi).abs() <= tol * scale_f(hi),
                    "{c:?}: λ = {l} > 0 but {value} is not at its upper bound {hi}"
                );
            } else if l < -tol {
                assert!(
                    (value - lo).abs() <= tol * scale_f(lo),
                    "{c:?}: λ = {l} < 0 but {value} is not at its lower bound {lo}"
                );
            }
        }
        let gmax = g
            .iter()
            .map(|v| crate::oracle::f64_of(*v).abs())
            .fold(0.0, f64::max);
        let fs = f.iter().map(|v| scale(*v)).fold(1.0, f64::max);
        assert!(gmax <= tol * fs * 10.0, "stationarity residual {gmax}");
        for i in 0..N {
            let (xi, lo, hi) = (
                crate::oracle::f64_of(x[i]),
                crate::oracle::f64_of(lower[i]),
                crate::oracle::f64_of(upper[i]),
            );
            assert!(
                xi >= lo - tol * scale_f(lo) && xi <= hi + tol * scale_f(hi),
                "x[{i}] = {xi} outside [{lo}, {hi}]"
            );
        }
        let ax = a * x;
        for i in 0..M {
            let (v, lo, hi) = (
                crate::oracle::f64_of(ax[i]),
                crate::oracle::f64_of(bl[i]),
                crate::oracle::f64_of(bu[i]),
            );
            assert!(
                v >= lo - tol * scale_f(lo) && v <= hi + tol * scale_f(hi),
                "row {i} = {v} outside [{lo}, {hi}]"
            );
        }
    }

    fn scale_f(v: f64) -> f64 {
        if v.is_finite() { v.abs().max(1.0) } else { 1.0 }
    }
}

pub mod random_qp {
    //! Random strictly convex QPs with a known solution, built the way DAQP's
    //! test generator builds them: `H = Q diag(σ) Qᵀ` with the eigenvalues
    //! spread log-uniformly over a chosen condition number, a random `x*`,
    //! random unit rows `A`, a chosen number of rows active at `x*` with
    //! known positive multipliers, the others with positive slack, and
    //! `f = −H x* − A_actᵀ λ*` so that the KKT conditions hold at `x*`.

    use nalgebra::{SMatrix, SVector};

    /// xorshift64* with a Box–Muller normal.
    #[derive(Debug)]
    pub struct Rng(pub u64);

    impl Rng {
        /// Uniform in [0, 1).
        pub fn uniform(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
        }

        /// Standard normal.
        pub fn normal(&mut self) -> f64 {
            let (u, v) = (self.uniform().max(1e-300), self.uniform());
            (-2.0 * u.ln()).sqrt() * (2.0 * core::f64::consts::PI * v).cos()
        }
    }

    /// A generated problem: `min ½xᵀHx + fᵀx` s.t. `−∞ ≤ A x ≤ b_u`, no bounds.
    #[derive(Debug)]
    pub struct RandomQp<const N: usize, const M: usize> {
        /// Hessian.
        pub h: SMatrix<f64, N, N>,
        /// Linear term.
        pub f: SVector<f64, N>,
        /// Rows.
        pub a: SMatrix<f64, M, N>,
        /// Upper bounds of the rows.
        pub bu: SVector<f64, M>,
        /// The solution.
        pub x: SVector<f64, N>,
    }

    impl<const N: usize, const M: usize> RandomQp<N, M> {
        /// The same problem with its objective times `factor` (`H` and `f`):
        /// the same solution, multipliers times `factor`. With `1 / κ` the
        /// eigenvalues of `H` span `[1/κ, 1]` instead of `[1, κ]`.
        pub fn scaled(mut self, factor: f64) -> Self {
            self.h *= factor;
            self.f *= factor;
            self
        }
    }

    /// An orthogonal matrix: Gram–Schmidt (twice, for accuracy) of a Gaussian one.
    fn orthogonal<const N: usize>(rng: &mut Rng) -> SMatrix<f64, N, N> {
        let mut q = SMatrix::<f64, N, N>::from_fn(|_, _| rng.normal());
        for j in 0..N {
            for _ in 0..2 {
                for k in 0..j {
                    let d = q.column(k).dot(&q.column(j));
                    let ck = q.column(k).into_owned();
                    q.column_mut(j).axpy(-d, &ck, 1.0);
                }
            }
            let n = q.column(j).norm();
            q.column_mut(j).unscale_mut(n);
        }
        q
    }

    /// A problem with condition number `kappa` and `active` active rows.
    pub fn generate<const N: usize, const M: usize>(
        rng: &mut Rng,
        kappa: f64,
        active: usize,
    ) -> RandomQp<N, M> {
        let q = orthogonal::<N>(rng);
        let sigma = SVector::<f64, N>::from_fn(|i, _| kappa.powf(i as f64 / (N - 1).max(1) as f64));
        let h = q * SMatrix::from_diagonal(&sigma) * q.transpose();
        let h = (h + h.transpose()) * 0.5;
        let x = SVector::<f64, N>::from_fn(|_, _| rng.normal());
        let mut a = SMatrix::<f64, M, N>::from_fn(|_, _| rng.normal());
        for i in 0..M {
            let n = a.row(i).norm();
            a.row_mut(i).unscale_mut(n);
        }
        let ax = a * x;
        let mut bu = SVector::<f64, M>::zeros();
        let mut g = h * x;
        for i in 0..M {
            if i < active {
                let lambda = 0.1 + 0.9 * rng.uniform();
                bu[i] = ax[i];
                g += a.row(i).transpose() * lambda;
            } else {
                bu[i] = ax[i] + 0.1 + 0.9 * rng.uniform();
            }
        }
        RandomQp { h, f: -g, a, bu, x }
    }
}

pub mod fuzz {
    //! The bodies of the fuzz targets in `fuzz/`, shared with the stable
    //! replay of their corpora (`tests/tests/fuzz_corpus.rs`).

    use ergo_core::decide::qp::{QpSolver, Settings, Status};
    use nalgebra::{SMatrix, SVector};

    /// `data` as little-endian f64s, one per call, zero once it runs out
    /// (a short last chunk is zero-padded).
    fn floats(data: &[u8]) -> impl FnMut() -> f64 + '_ {
        let mut values = data.chunks(8).map(|c| {
            let mut b = [0u8; 8];
            b[..c.len()].copy_from_slice(c);
            f64::from_le_bytes(b)
        });
        move || values.next().unwrap_or(0.0)
    }

    /// Decodes a QP with 4 variables and 3 rows from little-endian f64s
    /// (missing bytes are zero; `H` is symmetrised), solves it, warm-solves a
    /// perturbed linear term, then new rows written by `edit_rows` (zeros
    /// make the sparse row products likely) and new values on their
    /// pattern (`update_row_values`), and checks that a status is always
    /// set.
    pub fn qp(data: &[u8]) {
        let mut next = floats(data);
        let h = SMatrix::<f64, 4, 4>::from_fn(|_, _| next());
        let h = (h + h.transpose()) * 0.5;
        let f = SVector::<f64, 4>::from_fn(|_, _| next());
        let l = SVector::<f64, 4>::from_fn(|_, _| next());
        let u = SVector::<f64, 4>::from_fn(|_, _| next());
        let a = SMatrix::<f64, 3, 4>::from_fn(|_, _| next());
        let bl = SVector::<f64, 3>::from_fn(|_, _| next());
        let bu = SVector::<f64, 3>::from_fn(|_, _| next());
        let drift = SVector::<f64, 4>::from_fn(|_, _| next());
        let edited = SMatrix::<f64, 3, 4>::from_fn(|_, _| next());
        if let Ok(mut solver) = QpSolver::new(&h, &f, &l, &u, &a, &bl, &bu, Settings::default()) {
            let status = solver.solve();
            assert_ne!(status, Status::Unsolved);
            if solver.update_linear(&(f + drift), &l, &u, &bl, &bu).is_ok() {
                assert_ne!(solver.solve(), Status::Unsolved);
            }
            let edit = solver.edit_rows(|rows| *rows = edited);
            let status = solver.solve();
            assert_ne!(status, Status::Unsolved);
            assert_eq!(edit.is_err(), status == Status::InvalidData);
            let values = solver.update_row_values(|i, j| edited[(i, j)] * drift[j]);
            let status = solver.solve();
            assert_ne!(status, Status::Unsolved);
            assert_eq!(values.is_err(), status == Status::InvalidData);
        }
    }

    /// Decodes little-endian f64s (missing bytes are zero) into a 6×7
    /// Jacobian, a 7×7 mass matrix, two poses with unchecked quaternions,
    /// joint vectors, a twist and a time, and runs every control kernel on
    /// them: each must return a value or an error, never panic or hang.
    pub fn control(data: &[u8]) {
        use ergo_core::robot::contact_force::{PushDetector, external_wrench};
        use ergo_core::robot::impedance::{
            Impedance, ImpedanceGains, ImpedanceInput, damping_matrix,
        };
        use ergo_core::robot::retarget::Retarget;
        use ergo_core::robot::trajectory::PoseTrajectory;
        use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};

        let mut next = floats(data);
        let j = SMatrix::<f64, 6, 7>::from_fn(|_, _| next());
        let m = SMatrix::<f64, 7, 7>::from_fn(|_, _| next());
        let mut pose = || {
            let t = Translation3::new(next(), next(), next());
            let q = Quaternion::new(next(), next(), next(), next());
            Isometry3::from_parts(t, UnitQuaternion::new_unchecked(q))
        };
        let (actual, desired) = (pose(), pose());
        let q = SVector::<f64, 7>::from_fn(|_, _| next());
        let qd = SVector::<f64, 7>::from_fn(|_, _| next());
        let q_null = SVector::<f64, 7>::from_fn(|_, _| next());
        let twist = SVector::<f64, 6>::from_fn(|_, _| next());
        let (t, v_max, w_max, t_min) = (next(), next(), next(), next());
        let imp = Impedance::<f64, 7>::new(ImpedanceGains::default()).expect("default gains");
        let _ = imp.torques(&ImpedanceInput {
            jacobian: &j,
            mass_matrix: &m,
            actual: &actual,
            desired: &desired,
            desired_twist: &twist,
            q: &q,
            qd: &qd,
            q_null: &q_null,
        });
        let square = j.fixed_columns::<6>(0).into_owned();
        let _ = damping_matrix(&square, &square.transpose(), t);
        let _ = external_wrench(&j, &q, t);
        if let Ok(traj) = PoseTrajectory::with_speed_limits(actual, desired, v_max, w_max, t_min) {
            let _ = traj.sample(t);
        }
        let mut r = Retarget::<f64>::default();
        let _ = r.update(t, Vector3::new(twist[0], twist[1], twist[2]));
        let _ = r.update(v_max, Vector3::new(twist[3], twist[4], twist[5]));
        let mut p = PushDetector::default();
        let _ = p.update(t, &twist);
        let _ = p.update(w_max, &twist);
    }

    /// Reads `data` as little-endian f64s (zero once it runs out) and runs
    /// the robot model (FK, Jacobian, mass matrix, gravity, Coriolis, IK
    /// with arbitrary settings), the part target and the task state machine
    /// on them: each must return a value, an error or a status, never panic
    /// or hang.
    pub fn robot(data: &[u8]) {
        use ergo_core::body::Side;
        use ergo_core::robot::handover::{WorkspaceBox, robot_target};
        use ergo_core::robot::iiwa::{Iiwa14, IkSettings};
        use ergo_core::robot::task::{
            GripState, Inputs, Poses, RobotLink, Target, Task, TaskSettings,
        };
        use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};

        let mut next = floats(data);
        let mut pose = || {
            let t = Translation3::new(next(), next(), next());
            let q = Quaternion::new(next(), next(), next(), next());
            Isometry3::from_parts(t, UnitQuaternion::new_unchecked(q))
        };
        let (tool, target, base) = (pose(), pose(), pose());
        let q = SVector::<f64, 7>::from_fn(|_, _| next());
        let qd = SVector::<f64, 7>::from_fn(|_, _| next());
        let v = Vector3::new(next(), next(), next());
        let w = Vector3::new(next(), next(), next());
        let arm = Iiwa14::<f64>::new();
        let arm = arm.with_tool(tool, next(), v).unwrap_or(arm);
        let _ = arm.forward_kinematics(&q);
        let _ = arm.jacobian(&q);
        let _ = arm.mass_matrix(&q);
        let _ = arm.gravity_torques(&q, &w);
        let _ = arm.coriolis_torques(&q, &qd);
        let settings = IkSettings {
            max_iterations: (next().abs() % 200.0) as usize,
            damping: next(),
            position_tolerance: next(),
            orientation_tolerance: next(),
            max_step: next(),
            null_gain: next(),
        };
        let _ = arm.inverse_kinematics(&target, &qd, &settings);
        let _ = arm.inverse_kinematics(&target, &q, &IkSettings::default());
        if let Ok(b) = WorkspaceBox::new(v, v + w.abs()) {
            let _ = robot_target(&tool, &v, &w, &base, &b);
        }
        let poses = Poses {
            home: tool,
            part: target,
            presentation: [base, target],
        };
        let settings = TaskSettings {
            grasp_timeout: next(),
        };
        if let Ok(mut task) = Task::new(poses, settings) {
            for k in 0..64 {
                let x = next();
                let bits = x.to_bits();
                let bit = |i: u32| bits >> i & 1 == 1;
                let _ = task.update(&Inputs {
                    time: if bit(0) { x } else { f64::from(k) * 0.002 },
                    tool: [None, Some(Side::Right), Some(Side::Left)][(bits % 3) as usize],
                    body_fresh: bit(2),
                    link: [RobotLink::Commanding, RobotLink::Degraded, RobotLink::Lost]
                        [(bits >> 3) as usize % 3],
                    grip: [
                        GripState::Open,
                        GripState::Moving,
                        GripState::Holding,
                        GripState::Fault,
                    ][(bits >> 5) as usize % 4],
                    motion_done: bit(7),
                    target: bit(8).then_some(Target {
                        pose: target,
                        hand: if bit(9) { Side::Left } else { Side::Right },
                        time: next(),
                    }),
                    worker_moved: bit(10),
                    push: bit(11),
                });
            }
        }
    }
}

#[allow(unsafe_code)]
pub mod alloc_count {
    //! A counting global allocator for the no-allocation tests. A test
    //! binary installs it with
    //! `#[global_allocator] static GLOBAL: Counting = Counting;` and wraps
    //! the calls it checks in [`counted`]; only allocations on the calling
    //! thread while armed are counted.

    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;

    /// The allocator: the system's, counting.
    #[derive(Debug)]
    pub struct Counting;

    thread_local! {
        static ARMED: Cell<bool> = const { Cell::new(false) };
        // Per thread, so that tests running in parallel do not count each other's allocations.
        static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    }

    // SAFETY: every call forwards to the system allocator unchanged.
    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            if ARMED.with(Cell::get) {
                ALLOCATIONS.with(|n| n.set(n.get() + 1));
            }
            // SAFETY: forwarding the caller's layout to the system allocator.
            unsafe { System.alloc(layout) }
        }
        unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
            // SAFETY: `ptr` came from `System.alloc` with this layout.
            unsafe { System.dealloc(ptr, layout) }
        }
    }

    /// Runs `f` and returns its result with the number of allocations it
    /// made on this thread.
    pub fn counted<R>(f: impl FnOnce() -> R) -> (R, usize) {
        let before = ALLOCATIONS.with(Cell::get);
        ARMED.with(|a| a.set(true));
        let r = f();
        ARMED.with(|a| a.set(false));
        (r, ALLOCATIONS.with(Cell::get) - before)
    }
}

pub mod posture {
    //! The posture optimisation problems of the tests and benches: the
    //! sagittal workstation problem of ergo-core's [`SagittalWorkstation`]
    //! (3.4 kg tool, M̃ ≥ 80 %, part box, 2 cm CoP margin; the problem of
    //! `tests/data/posture/sagittal.json`) and the whole body standing on
    //! both feet with the right arm raised.

    use ergo_core::Real;
    use ergo_core::assess::muscle::ArmMuscles;
    use ergo_core::assess::workspace::{ArmRange, DEFAULT_GRID, scan};
    use ergo_core::body::Side;
    use ergo_core::body::anthropometry::{Anthropometry, Sex};
    use ergo_core::body::kinematics::{Kinematics, Posture};
    use ergo_core::body::model::BodyModel;
    use ergo_core::body::presets::{arm, sagittal, whole_body};
    use ergo_core::decide::optimal_posture::{
        ArmCapacity, CapacityTerm, Problem, SagittalWorkstation, TorqueLimits,
    };
    use ergo_core::observe::cop::Stance;
    use ergo_core::observe::load::Tool;
    use ergo_core::observe::sesc::Sesc;
    use ergo_core::real;
    use nalgebra::{SVector, Vector3};

    /// QP rows of the sagittal problem: 4 support edges, 3 box rows, capacity.
    pub const SAGITTAL_ROWS: usize = 8;
    /// QP rows of the whole-body problem: 6 closure rows, up to 8 support edges,
    /// the capacity (no box).
    pub const WHOLE_BODY_ROWS: usize = 20;

    fn anthropometry<T: Real>() -> Anthropometry<T> {
        Anthropometry::de_leva(Sex::Male, real(75.0), real(1.80)).expect("anthropometry")
    }

    fn degrees<T: Real, const N: usize>(d: [f64; N]) -> SVector<T, N> {
        SVector::from(d.map(|x| real::<T>(x.to_radians())))
    }

    /// The sagittal workstation problem of the reference data, right hand,
    /// from a stooped start with the forearm horizontal.
    #[derive(Debug)]
    pub struct Sagittal<T: Real> {
        /// What the problem borrows.
        pub workstation: SagittalWorkstation<T>,
        /// The start posture (standing on the right foot's neutral placement).
        pub start: Posture<T, { sagittal::JOINTS }>,
        /// A start a little further on, for warm re-optimisation.
        pub moved: Posture<T, { sagittal::JOINTS }>,
    }

    impl<T: Real> Sagittal<T> {
        /// The reference subject's workstation, hip 10°, knee 20°, ankle 10°,
        /// shoulder 45°, elbow 90°.
        pub fn new() -> Self {
            let workstation =
                SagittalWorkstation::new(&anthropometry::<T>(), Side::Right).expect("workstation");
            let q = degrees([10.0, 20.0, 10.0, 45.0, 90.0]);
            let model = &workstation.model;
            let start = Posture::standing(model, Side::Right, &q).expect("start");
            let moved = Posture::standing(
                model,
                Side::Right,
                &(q + degrees([0.5, 0.5, 0.0, 0.5, -0.5])),
            )
            .expect("moved");
            Self {
                workstation,
                start,
                moved,
            }
        }

        /// The problem with the 3.4 kg tool and the examples' part box;
        /// `seeded` keeps the workstation's three seeds.
        pub fn problem(&self, seeded: bool) -> Problem<'_, T, { sagittal::JOINTS }> {
            let tool = SagittalWorkstation::polishing_tool().expect("tool");
            let mut p = self
                .workstation
                .problem(tool, SagittalWorkstation::part_box());
            if !seeded {
                p.seeds = &[];
            }
            p
        }
    }

    impl<T: Real> Default for Sagittal<T> {
        fn default() -> Self {
            Self::new()
        }
    }

    /// `M_max` of ergo's workspace scan of `arm` over the sampled range, or
    /// over its sagittal plane (no abduction or rotation) if `planar`.
    pub fn capacity_max<T: Real>(
        arm: &BodyModel<T, 4>,
        muscles: &ArmMuscles<T>,
        planar: bool,
    ) -> T {
        let range = if planar {
            ArmRange::sagittal()
        } else {
            ArmRange::sampled()
        };
        let mut kin = Kinematics::new(arm);
        scan(
            &mut kin,
            &Posture::zero(),
            Side::Right,
            [0, 1, 2, 3],
            muscles,
            &range,
            &DEFAULT_GRID,
            &mut [],
        )
        .expect("scan")
        .max
    }

    const J: usize = whole_body::JOINTS;

    /// Everything the whole-body problem borrows: both feet planted, the
    /// right arm raised forward, the trunk bent a little.
    #[derive(Debug)]
    pub struct WholeBody<T: Real> {
        /// The body.
        pub model: BodyModel<T, J>,
        /// Its SESC parameters.
        pub sesc: Sesc<T, J>,
        /// The right arm.
        pub arm: BodyModel<T, 4>,
        /// Its muscles.
        pub muscles: ArmMuscles<T>,
        /// `M_max` of the arm's workspace scan.
        pub max: T,
        /// Joint lower bounds.
        pub lower: SVector<T, J>,
        /// Joint upper bounds.
        pub upper: SVector<T, J>,
        /// Seeds (none unless a test sets them).
        pub seeds: Vec<SVector<T, J>>,
        /// The start posture (standing on the right foot's neutral placement).
        pub start: Posture<T, J>,
        /// A start a little further on, for warm re-optimisation.
        pub moved: Posture<T, J>,
    }

    impl<T: Real> WholeBody<T> {
        /// The reference subject, the arm's `M_max` over its sampled range.
        pub fn new() -> Self {
            let a = anthropometry::<T>();
            let model = whole_body::model(&a).expect("model");
            let arm = arm::model(&a, Side::Right).expect("arm");
            let muscles = ArmMuscles::mobl().expect("muscles");
            let max = capacity_max(&arm, &muscles, false);
            let mut lower = SVector::<T, J>::repeat(real(-0.5));
            let mut upper = SVector::<T, J>::repeat(real(0.5));
            for leg in [whole_body::RIGHT_LEG, whole_body::LEFT_LEG] {
                lower[leg + 3] = T::zero();
                upper[leg + 3] = real(2.0);
                upper[leg] = real(1.5);
            }
            for (i, (l, u)) in [(0.0, 1.57), (0.0, 1.57), (-0.78, 0.78), (0.17, 2.09)]
                .into_iter()
                .enumerate()
            {
                lower[whole_body::RIGHT_ARM + i] = real(l);
                upper[whole_body::RIGHT_ARM + i] = real(u);
            }
            let mut q = SVector::<T, J>::zeros();
            q[whole_body::RIGHT_ARM] = real(1.2);
            q[whole_body::RIGHT_ARM + 1] = real(0.3);
            q[whole_body::RIGHT_ARM + 3] = real(0.5);
            q[whole_body::LUMBAR] = real(0.3);
            let start = Posture::standing(&model, Side::Right, &q).expect("start");
            let mut q2 = q;
            q2[whole_body::RIGHT_ARM + 3] += real(0.01);
            q2[whole_body::LUMBAR] += real(0.01);
            let moved = Posture::standing(&model, Side::Right, &q2).expect("moved");
            Self {
                sesc: Sesc::from_model(&model),
                model,
                arm,
                muscles,
                max,
                lower,
                upper,
                seeds: Vec::new(),
                start,
                moved,
            }
        }

        /// The problem with a 3.4 kg tool in the right hand and `M̃ ≥ 0.8`;
        /// `seeded` adds the seeds.
        pub fn problem(&self, seeded: bool) -> Problem<'_, T, J> {
            let tool = Tool::new(real(3.4), Vector3::zeros()).expect("tool");
            let mut p = Problem::new(
                &self.model,
                &self.sesc,
                Side::Right,
                tool,
                Stance::Double,
                TorqueLimits::whole_body(),
            );
            p.lower = self.lower;
            p.upper = self.upper;
            p.capacity = Some(ArmCapacity {
                model: &self.arm,
                muscles: &self.muscles,
                joints: ArmCapacity::<T>::whole_body(Side::Right),
                max: self.max,
                term: CapacityTerm::AtLeast(real(0.8)),
            });
            if seeded {
                p.seeds = &self.seeds;
            }
            p
        }
    }

    impl<T: Real> Default for WholeBody<T> {
        fn default() -> Self {
            Self::new()
        }
    }
}

pub mod cell_world {
    //! A scripted world around one [`ergo_cell::Cell`], for the cycle's
    //! tests: no simulator, every input chosen by the test. The robot stands
    //! at its home joints (the cycle's trajectory clock, not the arm, decides
    //! when a motion is done), the gripper closes or opens 0.3 s after it is
    //! told to, the worker stands with the right arm forward, and the test
    //! sets the link, the tool hand and what is wrong with the body state.

    use ergo_cell::{BodyInput, CellConfig, Duration, Inputs, Instant, Link, Output, RobotInput};
    use ergo_core::body::Side;
    use ergo_core::body::anthropometry::{Anthropometry, Sex};
    use ergo_core::body::kinematics::Posture;
    use ergo_core::body::presets::sagittal;
    use ergo_core::robot::iiwa::{Iiwa14, IkSettings};
    use ergo_core::robot::task::{Grip, GripState};
    use nalgebra::SVector;

    /// The FRI period of the world (2 ms, kim2019's 500 Hz).
    pub const PERIOD: Duration = Duration::from_millis(2);
    /// How long the gripper takes to close or open.
    const GRIP_TIME: Duration = Duration::from_millis(300);

    /// What the body state of a step is.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum BodyFault {
        /// Fresh, both sides, the followed character.
        None,
        /// No body state at all.
        Missing,
        /// Received 0.5 s ago.
        Stale,
        /// Of character 7.
        OtherCharacter,
        /// Only this side's posture mapped.
        OnlySide(Side),
    }

    /// The world.
    #[derive(Clone, Debug)]
    pub struct World {
        /// Now.
        pub now: Instant,
        /// The robot's joints (at rest).
        pub q: SVector<f64, 7>,
        /// The link the robot reports.
        pub link: Link,
        /// The recognised tool hand.
        pub tool: Option<Side>,
        /// What is wrong with the body state.
        pub body: BodyFault,
        /// External joint torques.
        pub tau_ext: SVector<f64, 7>,
        /// The gripper forced into its fault state.
        pub hand_fault: bool,
        grip: GripState,
        grip_done: Option<(Instant, GripState)>,
        postures: [Posture<f64, 5>; 2],
    }

    /// The cell's configuration for the standard subject (75 kg, 1.80 m).
    pub fn config() -> CellConfig<f64> {
        let a = Anthropometry::de_leva(Sex::Male, 75.0, 1.80).expect("subject");
        CellConfig::kim2019(a)
    }

    impl World {
        /// The world of `config`, the robot at its home joints (returned too).
        pub fn new(config: &CellConfig<f64>) -> Self {
            let robot = Iiwa14::new();
            let seed = SVector::from([0.0, 0.6, 0.0, -1.4, 0.0, 0.9, 0.0]);
            let home = robot
                .inverse_kinematics(&config.geometry.poses.home, &seed, &IkSettings::default())
                .expect("home IK")
                .q;
            let deg = |d: [f64; 5]| SVector::from(d.map(f64::to_radians));
            let standing = |side| {
                let model = sagittal::model(&config.subject, side).expect("model");
                Posture::standing(&model, side, &deg([10.0, 20.0, 10.0, 45.0, 90.0]))
                    .expect("posture")
            };
            Self {
                now: Instant::from_millis(1_000),
                q: home,
                link: Link::Commanding,
                tool: None,
                body: BodyFault::None,
                tau_ext: SVector::zeros(),
                hand_fault: false,
                grip: GripState::Open,
                grip_done: None,
                postures: [standing(Side::Left), standing(Side::Right)],
            }
        }

        /// The inputs of this step.
        pub fn inputs(&self) -> Inputs<f64> {
            let fresh = |sides| BodyInput {
                character: 0,
                received: self.now - Duration::from_millis(4),
                sides,
            };
            let [left, right] = self.postures.map(Some);
            let body = match self.body {
                BodyFault::None => Some(fresh([left, right])),
                BodyFault::Missing => None,
                BodyFault::Stale => Some(BodyInput {
                    received: self.now - Duration::from_millis(500),
                    ..fresh([left, right])
                }),
                BodyFault::OtherCharacter => Some(BodyInput {
                    character: 7,
                    ..fresh([left, right])
                }),
                BodyFault::OnlySide(Side::Left) => Some(fresh([left, None])),
                BodyFault::OnlySide(Side::Right) => Some(fresh([None, right])),
            };
            Inputs {
                now: self.now,
                robot: RobotInput {
                    q: self.q,
                    tau_ext: self.tau_ext,
                    link: self.link,
                },
                body,
                grip: if self.hand_fault {
                    GripState::Fault
                } else {
                    self.grip
                },
                tool: self.tool,
            }
        }

        /// Applies the cell's gripper command and advances one period.
        pub fn advance(&mut self, out: &Output<f64>) {
            let target = match out.grip {
                Grip::Close => Some(GripState::Holding),
                Grip::Open => Some(GripState::Open),
                Grip::Keep => None,
            };
            if let Some(t) = target.filter(|&t| t != self.grip) {
                self.grip = GripState::Moving;
                self.grip_done = Some((self.now + GRIP_TIME, t));
            }
            if let Some((_, t)) = self.grip_done.filter(|(at, _)| self.now >= *at) {
                self.grip = t;
                self.grip_done = None;
            }
            self.now = self.now + PERIOD;
        }
    }
}
