//! Instruction counts of the kernels under callgrind: one kernel
//! per run, selected by name, measured inside `icount::measure`.
//!
//! `benches/icount.sh` builds this and runs every kernel under
//! `valgrind --tool=callgrind --toggle-collect='icount::measure*'`; by hand:
//! `cargo bench -p ergo-core --bench icount -- list`.

use std::hint::black_box;

use ergo_core::Real;
use ergo_core::body::Side;
use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_core::body::kinematics::{Jacobian, Kinematics};
use ergo_core::body::model::BodyModel;
use ergo_core::body::presets::{sagittal, whole_body};
use ergo_core::observe::cop::Stance;
use ergo_core::real;
use nalgebra::{SVector, Vector3};

mod workloads;
use workloads::*;

const KERNELS: [&str; 8] = [
    "bundle",
    "fk_all_jacobians",
    "com_jacobian",
    "overloading",
    "overloading_double",
    "overloading_from_q",
    "kalman_step",
    "identification_21",
];

/// The measured region: callgrind counts only inside this function.
#[inline(never)]
fn measure<R>(f: impl FnOnce() -> R) -> R {
    black_box(f())
}

fn run<T: Real, const N: usize, const P: usize>(
    kernel: &str,
    model: &BodyModel<T, N>,
    axes: [bool; 3],
) {
    let stance = Stance::Single(Side::Right);
    let p = posture::<T, N>(0);
    let mut kin = Kinematics::new(model);
    let mut jac = Jacobian::zeros();
    match kernel {
        "bundle" => {
            measure(|| bundle(&mut kin, black_box(&p), &mut jac));
        }
        "fk_all_jacobians" => {
            let _ = measure(|| fk_all_jacobians(&mut kin, black_box(&p), &mut jac));
        }
        "com_jacobian" => {
            let _ = measure(|| com_with_jacobian(&mut kin, black_box(&p)));
        }
        "overloading" => {
            kin.update(&p).expect("posture");
            let w = Overload::new(&kin, stance);
            let _ = measure(|| w.run(black_box(&kin)));
        }
        "overloading_double" => {
            kin.update(&p).expect("posture");
            if model.foot(Side::Left).is_ok() {
                let w = Overload::new(&kin, Stance::Double);
                let _ = measure(|| w.run(black_box(&kin)));
            }
        }
        "overloading_from_q" => {
            kin.update(&p).expect("posture");
            let w = Overload::new(&kin, stance);
            let mut scratch = Kinematics::new(model);
            let _ = measure(|| {
                scratch.update(black_box(&p)).expect("posture");
                w.run(&scratch)
            });
        }
        "kalman_step" => {
            let mut f = kalman::<T>();
            let sample = Vector3::new(real(0.01), real(0.0), real(1.0));
            let _ = measure(|| f.step(black_box(&sample)));
        }
        "identification_21" => {
            let id = Identify::<T, N, P>::new(model, axes);
            let _ = measure(|| id.run(black_box(&id.rows)));
        }
        other => panic!("unknown kernel {other}; try `list`"),
    }
}

const QP: [&str; 6] = [
    "qp_cold_20x40",
    "qp_warm_20x40",
    "hand_load_4",
    "hand_load_8",
    "hand_load_8_cold",
    "hand_load_8_update",
];

fn run_qp<T: Real>(kernel: &str) {
    use workloads::qp::*;
    let mut ws = workspace::<T>();
    match kernel {
        "qp_cold_20x40" => {
            let data = problem::<T>(1);
            let _ = measure(|| cold(&mut ws, black_box(&data)));
        }
        "qp_warm_20x40" => {
            // A jitter of the linear term (σ = 0.1) that changes the active set.
            let (_, f, _, bu) = problem::<T>(0);
            let f = f + SVector::<T, N>::from_fn(|i, _| real(0.1 * ((i as f64) * 2.7).sin()));
            let _ = measure(|| warm(&mut ws, black_box(&f), &bu));
        }
        "hand_load_4" => {
            let _ = measure(hand_load_4::<T>);
        }
        "hand_load_8" => {
            let _ = measure(hand_load_8::<T>);
        }
        "hand_load_8_cold" => {
            let mut p = hand_load_8_workspace::<T>();
            let _ = measure(|| hand_load_8_cold(&mut p));
        }
        "hand_load_8_update" => {
            let mut p = hand_load_8_workspace::<T>();
            let _ = measure(|| hand_load_8_update(&mut p));
        }
        other => panic!("unknown kernel {other}; try `list`"),
    }
}

const POSTURE: [&str; 8] = [
    "sagittal_cold",
    "sagittal_cold_3_seeds",
    "sagittal_warm",
    "sagittal_cold_resumed",
    "whole_body_cold",
    "whole_body_warm",
    "whole_body_cold_resumed",
    "report",
];

/// A cold optimisation spread over calls: `begin`, then `resume` with one
/// SQP iteration per call (a control cycle's share) until it is done.
fn cold_resumed<T: Real, const N: usize, const M: usize>(
    opt: &mut ergo_core::decide::optimal_posture::Optimizer<T, N, M>,
    p: &ergo_core::decide::optimal_posture::Problem<'_, T, N>,
    start: &ergo_core::body::kinematics::Posture<T, N>,
) -> ergo_core::decide::optimal_posture::Solution<T, N> {
    use ergo_core::decide::optimal_posture::{Progress, Start};
    opt.begin(p, start, Start::Cold).expect("begin");
    loop {
        if let Progress::Done(s) = opt.resume(p, 1).expect("resume") {
            return s;
        }
    }
}

fn run_posture<T: Real>(kernel: &str) {
    use ergo_core::body::presets::{sagittal, whole_body};
    use workloads::posture::*;
    let s = Sagittal::<T>::new();
    let mut opt = optimizer::<T, { sagittal::JOINTS }, SAGITTAL_ROWS>();
    let w = WholeBody::<T>::new();
    let mut wopt = optimizer::<T, { whole_body::JOINTS }, WHOLE_BODY_ROWS>();
    let (plain, seeded, whole) = (s.problem(false), s.problem(true), w.problem(false));
    match kernel {
        "sagittal_cold" => {
            let _ = measure(|| cold(&mut opt, &plain, black_box(&s.start)));
        }
        "sagittal_cold_3_seeds" => {
            let _ = measure(|| cold(&mut opt, &seeded, black_box(&s.start)));
        }
        "sagittal_warm" => {
            let _ = cold(&mut opt, &plain, &s.start);
            let _ = measure(|| warm(&mut opt, &plain, black_box(&s.moved)));
        }
        "sagittal_cold_resumed" => {
            let _ = measure(|| cold_resumed(&mut opt, &plain, black_box(&s.start)));
        }
        "whole_body_cold" => {
            let _ = measure(|| cold(&mut wopt, &whole, black_box(&w.start)));
        }
        "whole_body_cold_resumed" => {
            let _ = measure(|| cold_resumed(&mut wopt, &whole, black_box(&w.start)));
        }
        "whole_body_warm" => {
            let _ = cold(&mut wopt, &whole, &w.start);
            let _ = measure(|| warm(&mut wopt, &whole, black_box(&w.moved)));
        }
        "report" => {
            let line = |name: &str,
                        st: ergo_core::decide::optimal_posture::Status,
                        it: usize,
                        ev: usize,
                        f0: T,
                        f: T| {
                println!(
                    "{name:<22} {st:?}, {it} iterations, {ev} evaluations, objective {f0:?} -> {f:?}"
                );
            };
            let r = cold(&mut opt, &plain, &s.start);
            line(
                "sagittal cold",
                r.status,
                r.info.iterations,
                r.info.evaluations,
                r.before.objective,
                r.after.objective,
            );
            let r = warm(&mut opt, &plain, &s.moved);
            line(
                "sagittal warm",
                r.status,
                r.info.iterations,
                r.info.evaluations,
                r.before.objective,
                r.after.objective,
            );
            let r = cold(&mut opt, &seeded, &s.start);
            line(
                "sagittal cold 3 seeds",
                r.status,
                r.info.iterations,
                r.info.evaluations,
                r.before.objective,
                r.after.objective,
            );
            let r = cold(&mut wopt, &whole, &w.start);
            line(
                "whole body cold",
                r.status,
                r.info.iterations,
                r.info.evaluations,
                r.before.objective,
                r.after.objective,
            );
            let r = warm(&mut wopt, &whole, &w.moved);
            line(
                "whole body warm",
                r.status,
                r.info.iterations,
                r.info.evaluations,
                r.before.objective,
                r.after.objective,
            );
        }
        other => panic!("unknown kernel {other}; try `list`"),
    }
}

const ROBOT: [&str; 1] = ["inverse_kinematics"];

/// The workload of `benches/iiwa.rs`: a 1 kg tool 0.1 m past the flange,
/// the IK seeded 0.1 rad off every joint.
fn run_robot<T: Real>(kernel: &str) {
    use ergo_core::robot::iiwa::{Iiwa14, IkSettings};
    use nalgebra::Isometry3;
    let tcp = Isometry3::translation(T::zero(), T::zero(), real(0.1));
    let arm = Iiwa14::<T>::new()
        .with_tool(tcp, real(1.0), Vector3::zeros())
        .expect("tool");
    let q = SVector::<T, 7>::from([0.3, 0.6, -0.2, -1.2, 0.4, 0.8, 0.1].map(real::<T>));
    let target = arm.forward_kinematics(&q).expect("fk");
    let seed = q.add_scalar(real(0.1));
    let settings = IkSettings::default();
    match kernel {
        "inverse_kinematics" => {
            let _ =
                measure(|| arm.inverse_kinematics(black_box(&target), black_box(&seed), &settings));
        }
        other => panic!("unknown kernel {other}; try `list`"),
    }
}

const CAPACITY: [&str; 5] = [
    "manipulability_6x7",
    "manipulability_3x4",
    "muscular_manipulability",
    "fatigue_step_20",
    "workspace_scan",
];

fn run_capacity<T: Real>(kernel: &str) {
    use workloads::capacity::*;
    let arm = Arm::<T>::new();
    let mut kin = arm.kinematics();
    match kernel {
        "manipulability_6x7" => {
            let j = jacobian_6x7::<T>();
            let _ = measure(|| manipulability(black_box(&j)));
        }
        "manipulability_3x4" => {
            let j = jacobian_3x4::<T>();
            let _ = measure(|| manipulability(black_box(&j)));
        }
        "muscular_manipulability" => {
            let _ = measure(|| arm.muscular(&mut kin, black_box(&arm.posture)));
        }
        "fatigue_step_20" => {
            let mut f = Fatigue20::<T>::new();
            let _ = measure(|| f.step(black_box(real(0.01))));
        }
        "workspace_scan" => {
            let _ = measure(|| arm.scan(&mut kin));
        }
        other => panic!("unknown kernel {other}; try `list`"),
    }
}

const CONTROL: [&str; 5] = [
    "impedance_torques_7",
    "cartesian_inertia_7",
    "damping_matrix_6",
    "external_wrench_7",
    "inverse_kinematics_near_seed",
];

fn run_control<T: Real>(kernel: &str) {
    use ergo_core::robot::contact_force::external_wrench;
    use ergo_core::robot::impedance::{cartesian_inertia, damping_matrix};
    use workloads::control::{Cycle, Lbr};
    let w = Cycle::<T>::new();
    let lbr = Lbr::<T>::new();
    match kernel {
        "impedance_torques_7" => {
            let input = w.input();
            let _ = measure(|| w.imp.torques(black_box(&input)));
        }
        "cartesian_inertia_7" => {
            let _ = measure(|| cartesian_inertia(black_box(&w.j), black_box(&w.m)));
        }
        "damping_matrix_6" => {
            let _ = measure(|| damping_matrix(black_box(&w.k), black_box(&w.lambda), real(0.7)));
        }
        "external_wrench_7" => {
            let _ = measure(|| external_wrench(black_box(&w.j), black_box(&w.tau), real(0.0)));
        }
        "inverse_kinematics_near_seed" => {
            let _ = measure(|| {
                lbr.arm.inverse_kinematics(
                    black_box(&lbr.target),
                    black_box(&lbr.seed),
                    &lbr.settings,
                )
            });
        }
        other => panic!("unknown kernel {other}; try `list`"),
    }
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    if args.first().is_none_or(|a| a == "list") {
        for scalar in ["f64", "f32"] {
            for k in CAPACITY {
                println!("capacity {scalar} {k}");
            }
            for k in CONTROL {
                println!("control {scalar} {k}");
            }
            for k in QP {
                println!("qp {scalar} {k}");
            }
            for k in POSTURE.iter().filter(|k| **k != "report") {
                println!("posture {scalar} {k}");
            }
            for k in ROBOT {
                println!("robot {scalar} {k}");
            }
        }
        for preset in ["sagittal", "whole_body"] {
            for scalar in ["f64", "f32"] {
                for k in KERNELS {
                    if !(preset == "sagittal" && k == "overloading_double") {
                        println!("{preset} {scalar} {k}");
                    }
                }
            }
        }
        return;
    }
    let [preset, scalar, kernel] = [&args[0], &args[1], &args[2]];
    let a64 = Anthropometry::<f64>::de_leva(Sex::Male, 75.0, 1.80).expect("anthropometry");
    let a32 = Anthropometry::<f32>::de_leva(Sex::Male, 75.0, 1.80).expect("anthropometry");
    match (preset.as_str(), scalar.as_str()) {
        ("capacity", "f64") => run_capacity::<f64>(kernel),
        ("qp", "f64") => run_qp::<f64>(kernel),
        ("posture", "f64") => run_posture::<f64>(kernel),
        ("posture", "f32") => run_posture::<f32>(kernel),
        ("robot", "f64") => run_robot::<f64>(kernel),
        ("robot", "f32") => run_robot::<f32>(kernel),
        ("qp", "f32") => run_qp::<f32>(kernel),
        ("capacity", "f32") => run_capacity::<f32>(kernel),
        ("control", "f64") => run_control::<f64>(kernel),
        ("control", "f32") => run_control::<f32>(kernel),
        ("sagittal", "f64") => run::<f64, 5, 12>(
            kernel,
            &sagittal::model(&a64, Side::Right).expect("model"),
            SAGITTAL_AXES,
        ),
        ("sagittal", "f32") => run::<f32, 5, 12>(
            kernel,
            &sagittal::model(&a32, Side::Right).expect("model"),
            SAGITTAL_AXES,
        ),
        ("whole_body", "f64") => {
            run::<f64, 23, 32>(kernel, &whole_body::model(&a64).expect("model"), [true; 3])
        }
        ("whole_body", "f32") => {
            run::<f32, 23, 32>(kernel, &whole_body::model(&a32).expect("model"), [true; 3])
        }
        other => panic!("unknown preset/scalar {other:?}"),
    }
}
