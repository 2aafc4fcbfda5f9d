//! No observation kernel allocates: a counting global allocator, armed only
//! around the kernel calls of this thread, must see no allocation.

use ergo_core::assess::fatigue::{Fatigue, FatigueParams};
use ergo_core::assess::manipulability::Manipulability;
use ergo_core::assess::muscle::{ArmMuscles, muscular_manipulability};
use ergo_core::assess::workspace::{ArmRange, scan};
use ergo_core::body::Side;
use ergo_core::body::environment::Environment;
use ergo_core::body::kinematics::{Jacobian, Kinematics, Posture, Wrench};
use ergo_core::body::presets::whole_body;
use ergo_core::decide::handload::{Contact, HandLoad2};
use ergo_core::decide::qp::{QpSolver, Settings as QpSettings, Status as QpStatus};
use ergo_core::math::RankSettings;
use ergo_core::observe::cop::{Stance, cop};
use ergo_core::observe::identification::{Selection, SescIdentification, select_poses};
use ergo_core::observe::kalman::{ComFilter, KalmanSettings};
use ergo_core::observe::load::{HandLoads, Tool};
use ergo_core::observe::overloading::{joint_torques, overloading_torques};
use ergo_core::observe::polygon::SupportPolygon;
use ergo_core::observe::sesc::Sesc;
use ergo_tests::alloc_count::{Counting, counted};
use ergo_tests::subject;
use nalgebra::{SVector, Vector3};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn observation_kernels_do_not_allocate() {
    // The canary: the counter works.
    let (_, n) = counted(|| std::hint::black_box(vec![1u8; 16]));
    assert_eq!(n, 1);

    let a = subject::anthropometry::<f64>().expect("anthropometry");
    let (model, n) = counted(|| whole_body::model(&a).expect("model"));
    assert_eq!(n, 0, "building a preset allocated");
    let sag = subject::sagittal::<f32>().expect("model");
    // The caller owns the storage of recorded calibration poses and of the scan table.
    let mut rows = Vec::with_capacity(40);
    let mut table = vec![0.0; 3 * 3 * 3 * 4];
    let arm_model = subject::arm::<f64>().expect("model");
    let muscles = ArmMuscles::mobl().expect("muscles");
    let (_, n) = counted(|| {
        let env = Environment::default();
        let mut p = Posture::<f64, 23>::zero();
        p.q = SVector::from_fn(|i, _| 0.05 * i as f64);
        let kin = Kinematics::compute(&model, &p).expect("kin");
        kin.hand_jacobian(Side::Right, &mut Jacobian::zeros())
            .expect("jacobian");
        let _ = kin.com_jacobian();
        let _ = kin.gravity(&env);
        let sesc = Sesc::from_model(&model);
        let tool = Tool::new(3.4, Vector3::new(0.0, 0.0, -0.05)).expect("tool");
        let _ = sesc.with_tool(&model, Side::Right, &tool).expect("eq. 4");
        let loads = HandLoads::tool(&kin, Side::Right, &tool, &env)
            .and_then(|l| l.with_wrench(&kin, Side::Left, Wrench::force(Vector3::x())))
            .expect("loads");
        let zero = Vector3::zeros();
        let ov = overloading_torques(&kin, &sesc, &loads, Stance::Double, &zero, &env).expect("ΔΓ");
        let _ = joint_torques(&kin, &ov.with, &loads, &env).expect("Γ_wt");
        let _ = cop(&kin.com(), &zero, &env).expect("cop");
        let poly = SupportPolygon::<f64>::of_feet(&kin, Stance::Double).expect("polygon");
        let _ = poly.signed_distance(&kin.com().xy());
        let _ = poly.half_planes();
        let mut f = ComFilter::new(KalmanSettings::new(120.0)).expect("filter");
        for k in 0..10 {
            let _ = f
                .step(&Vector3::new(0.01 * k as f64, 0.0, 1.0))
                .expect("step");
        }
        let sel = Selection::<32>::structural(&model, [true; 3]).expect("selection");
        let mut id = SescIdentification::new(sel, sesc).expect("id");
        for k in 0..40 {
            p.q = SVector::from_fn(|i, _| ((i * 7 + k * 13) % 11) as f64 * 0.2 - 1.0);
            let kin = Kinematics::compute(&model, &p).expect("kin");
            rows.push(id.rows(&kin, &kin.com().xy()).expect("rows"));
        }
        let mut chosen = [0usize; 20];
        select_poses(&rows, &mut chosen).expect("selection");
        for r in &rows {
            id.add_rows(r).expect("rows");
        }
        let _ = id.solve(&RankSettings::default());
        // The capacity kernels.
        let arm = &arm_model;
        let mut kin = Kinematics::new(arm);
        kin.update(&Posture::new(
            Vector3::zeros(),
            SVector::from([0.4, 0.5, 0.1, 1.2]),
        ))
        .expect("posture");
        let mut j = Jacobian::zeros();
        kin.hand_jacobian(Side::Right, &mut j).expect("jacobian");
        let m = Manipulability::of(&j.joints).expect("svd");
        let _ = m
            .velocity_radius(&SVector::from([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]))
            .expect("radius");
        let _ = kin
            .hand_force_torques(&env, Side::Right, &Vector3::x())
            .expect("eq. 6");
        let _ = muscular_manipulability(&kin, Side::Right, [0, 1, 2, 3], &muscles).expect("eq. 18");
        let _ = scan(
            &mut kin,
            &Posture::zero(),
            Side::Right,
            [0, 1, 2, 3],
            &muscles,
            &ArmRange::sampled(),
            &[3, 3, 3, 4],
            &mut table,
        )
        .expect("scan");
        let params = FatigueParams::new(SVector::<f64, 20>::repeat(500.0), SVector::repeat(1.0))
            .expect("params");
        let mut fatigue = Fatigue::rested();
        fatigue
            .step(&params, &SVector::repeat(10.0), 0.01)
            .expect("step");
        let _ = params.endurance(3, 10.0, 0.2, 0.9).expect("endurance");
        // The QP solver, cold and warm, and the hand-load QP.
        let h = nalgebra::Matrix3::new(4.0, 1.0, 0.0, 1.0, 3.0, 0.5, 0.0, 0.5, 2.0);
        let a = nalgebra::Matrix2x3::new(1.0, 1.0, 1.0, 1.0, -1.0, 0.0);
        let (lo, hi) = (
            SVector::<f64, 3>::repeat(-1.0),
            SVector::<f64, 3>::repeat(1.0),
        );
        let (bl, bu) = (
            nalgebra::Vector2::new(0.5, -0.2),
            nalgebra::Vector2::new(0.5, 0.2),
        );
        let mut qp = QpSolver::new(
            &h,
            &Vector3::new(1.0, -1.0, 0.5),
            &lo,
            &hi,
            &a,
            &bl,
            &bu,
            QpSettings::default(),
        )
        .expect("qp");
        assert_eq!(qp.solve(), QpStatus::Solved);
        qp.update_linear(&Vector3::new(0.8, -1.2, 0.4), &lo, &hi, &bl, &bu)
            .expect("update");
        assert_eq!(qp.solve(), QpStatus::Solved);
        qp.update_rows(&(a * 0.9)).expect("rows");
        assert_eq!(qp.solve(), QpStatus::Solved);
        let side = |y: f64, robot: bool| {
            let n = Vector3::new(0.0, -y.signum(), 0.0);
            let p = Vector3::new(0.0, y, 0.0);
            if robot {
                Contact::robot(p, n)
            } else {
                Contact::human(p, n)
            }
        };
        let contacts = [side(0.15, false), side(-0.15, false)];
        let mut load = HandLoad2::new(
            &nalgebra::Isometry3::identity(),
            &Vector3::zeros(),
            5.0,
            9.81,
            &contacts,
        )
        .expect("hand load");
        let _ = load.solve().forces.expect("balanced");
        let pose = nalgebra::Isometry3::identity();
        load.update(&pose, &Vector3::zeros(), 6.0, 9.81, &contacts)
            .expect("hand load");
        let _ = load.solve().forces.expect("balanced");
        load.reset();
        let _ = load.solve().forces.expect("balanced");
        // And the f32 path.
        let kin = Kinematics::compute(&sag, &Posture::zero()).expect("kin");
        kin.hand_jacobian(Side::Right, &mut Jacobian::zeros())
            .expect("jacobian");
    });
    assert_eq!(n, 0, "a kernel allocated");
}

#[test]
fn posture_optimisation_does_not_allocate() {
    use ergo_core::decide::optimal_posture::{
        Optimizer, Progress, SagittalWorkstation, Settings, Start,
    };
    let a = subject::anthropometry::<f64>().expect("anthropometry");
    let q = SVector::from([0.1, 0.3, 0.1, 0.8, 1.5]);
    let (_, n) = counted(|| {
        let w = SagittalWorkstation::new(&a, Side::Right).expect("workstation");
        let tool = SagittalWorkstation::polishing_tool().expect("tool");
        let p = w.problem(tool, SagittalWorkstation::part_box());
        let start = Posture::standing(&w.model, Side::Right, &q).expect("start");
        let mut opt = Optimizer::<f64, 5, 8>::new(Settings::default()).expect("optimiser");
        let cold = opt.solve(&p, &start, Start::Cold).expect("solve");
        let warm = opt.solve(&p, &start, Start::Warm).expect("solve");
        opt.begin(&p, &start, Start::Cold).expect("begin");
        let mut spread = None;
        for _ in 0..200 {
            if let Progress::Done(s) = opt.resume(&p, 1).expect("resume") {
                spread = Some(s);
                break;
            }
        }
        std::hint::black_box((cold, warm, spread, opt.active().count()));
    });
    assert_eq!(n, 0, "the posture optimiser allocated");
}

#[test]
fn control_kernels_do_not_allocate() {
    use ergo_core::robot::contact_force::{PushDetector, external_wrench};
    use ergo_core::robot::impedance::{
        Impedance, ImpedanceGains, ImpedanceInput, cartesian_inertia,
    };
    use ergo_core::robot::retarget::Retarget;
    use ergo_core::robot::trajectory::PoseTrajectory;
    use nalgebra::{Isometry3, SMatrix};

    let j = SMatrix::<f64, 6, 7>::from_fn(|r, c| if r == c { 1.0 } else { 0.1 * (r + c) as f64 });
    let m = SMatrix::<f64, 7, 7>::from_fn(|r, c| if r == c { 2.0 } else { 0.05 });
    let (_, n) = counted(|| {
        let start = Isometry3::translation(0.5, 0.0, 0.4);
        let goal = Isometry3::translation(0.5, 0.2, 0.5);
        let traj =
            PoseTrajectory::with_speed_limits(start, goal, 0.25, 0.5, 1.0).expect("trajectory");
        let desired = traj.sample(0.7);
        let imp = Impedance::<f64, 7>::new(ImpedanceGains::default()).expect("gains");
        let q = SVector::from_fn(|i, _| 0.1 * i as f64);
        let out = imp
            .torques(&ImpedanceInput {
                jacobian: &j,
                mass_matrix: &m,
                actual: &start,
                desired: &desired.pose,
                desired_twist: &desired.twist,
                q: &q,
                qd: &q,
                q_null: &SVector::zeros(),
            })
            .expect("τ");
        let lambda = cartesian_inertia(&j, &m).expect("Λ");
        let f = external_wrench(&j, &out.torque, 0.01).expect("F");
        let mut push = PushDetector::default();
        let mut retarget = Retarget::default();
        let fired = push.update(0.0, &f);
        let new = retarget.update(0.0, Vector3::zeros());
        std::hint::black_box((out, lambda, fired, new));
    });
    assert_eq!(n, 0, "a control kernel allocated");
}

#[test]
fn iiwa_kernels_do_not_allocate() {
    use ergo_core::robot::iiwa::{Iiwa14, IkSettings};
    use nalgebra::Isometry3;
    let q = SVector::<f64, 7>::from([0.3, 0.6, -0.2, -1.2, 0.4, 0.8, 0.1]);
    let (_, n) = counted(|| {
        let arm = Iiwa14::<f64>::new()
            .with_tool(Isometry3::translation(0.0, 0.0, 0.1), 1.0, Vector3::zeros())
            .expect("tool");
        let target = arm.forward_kinematics(&q).expect("fk");
        let _ = arm.jacobian(&q).expect("jacobian");
        let _ = arm.mass_matrix(&q).expect("mass");
        let _ = arm.gravity_torques(&q, &Vector3::new(0.0, 0.0, -9.81));
        let _ = arm.coriolis_torques(&q, &q).expect("coriolis");
        let seed = q.add_scalar(0.1);
        let _ = arm
            .inverse_kinematics(&target, &seed, &IkSettings::default())
            .expect("ik");
        // And the f32 path.
        let arm = Iiwa14::<f32>::new();
        let _ = arm.mass_matrix(&q.cast()).expect("mass");
    });
    assert_eq!(n, 0, "an iiwa kernel allocated");
}

#[test]
fn the_control_cycle_does_not_allocate() {
    use ergo_cell::Cell;
    use ergo_tests::cell_world::{World, config};
    let c = config();
    let mut world = World::new(&c);
    let (cell, n) = counted(|| Cell::new(&c, &world.q).expect("cell"));
    assert_eq!(n, 0, "building the cell allocated");
    let mut cell = cell;
    world.tool = Some(Side::Right);
    let (mut allocations, mut plans, mut torques) = (0, 0, 0);
    // Through homing, picking, the spread optimisation and the hand-over.
    for _ in 0..6_000 {
        let inputs = world.inputs();
        let (out, n) = counted(|| cell.step(&inputs, &mut ()));
        allocations += n;
        plans += usize::from(out.plan.is_some());
        torques += usize::from(matches!(out.command, ergo_cell::Command::Torque(_)));
        world.advance(&out);
    }
    assert!(
        plans >= 1 && torques > 5_000,
        "the run went through the task"
    );
    assert_eq!(allocations, 0, "a cycle step allocated");
}
