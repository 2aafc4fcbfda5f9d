//! Bad input gives an error that names the field, and arbitrary floats never panic.

use ergo_core::body::Side;
use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_core::body::environment::Environment;
use ergo_core::body::kinematics::{Jacobian, Kinematics, Posture, Wrench};
use ergo_core::body::model::{BodyModel, LinkId};
use ergo_core::body::presets::{sagittal, whole_body};
use ergo_core::math::RankSettings;
use ergo_core::observe::cop::{GroundReaction, Stance, cop};
use ergo_core::observe::identification::{Selection, SescIdentification};
use ergo_core::observe::kalman::{ComFilter, KalmanSettings};
use ergo_core::observe::load::{HandLoads, Tool};
use ergo_core::observe::overloading::{joint_torques, overloading_torques};
use ergo_core::observe::polygon::SupportPolygon;
use ergo_core::observe::sesc::Sesc;
use ergo_core::{Error, Input};
use ergo_tests::subject;
use nalgebra::{Quaternion, SVector, UnitQuaternion, Vector2, Vector3};
use proptest::prelude::*;

#[test]
fn postures_name_the_bad_coordinate() {
    let model = subject::sagittal::<f64>().expect("model");
    let mut p = Posture::<f64, 5>::zero();
    p.q[3] = f64::NAN;
    let e = Kinematics::compute(&model, &p).err();
    assert_eq!(e, Some(Error::NotFinite(Input::JointAngle(3))));
    assert_eq!(
        e.map(|e| e.to_string()).as_deref(),
        Some("joint angle q[3] is not finite")
    );
    let mut p = Posture::<f64, 5>::zero();
    p.position.y = f64::INFINITY;
    assert_eq!(
        Kinematics::compute(&model, &p).err(),
        Some(Error::NotFinite(Input::BasePosition))
    );
    let mut p = Posture::<f64, 5>::zero();
    p.orientation = UnitQuaternion::new_unchecked(Quaternion::new(0.0, 0.0, 0.0, 0.0));
    assert_eq!(
        Kinematics::compute(&model, &p).err(),
        Some(Error::OutOfRange(Input::BaseOrientation))
    );
}

#[test]
fn anthropometry_and_models_name_the_bad_parameter() {
    assert_eq!(
        Anthropometry::<f64>::de_leva(Sex::Male, 0.0, 1.8).err(),
        Some(Error::NotPositive(Input::BodyMass))
    );
    assert_eq!(
        Anthropometry::<f64>::de_leva(Sex::Female, -60.0, 1.7).err(),
        Some(Error::NotPositive(Input::BodyMass))
    );
    assert_eq!(
        Anthropometry::<f64>::de_leva(Sex::Male, 75.0, f64::NAN).err(),
        Some(Error::NotFinite(Input::Stature))
    );
    let mut a = subject::anthropometry::<f64>().expect("anthropometry");
    a.thigh.mass = -1.0;
    assert_eq!(
        whole_body::model(&a).err(),
        Some(Error::NotPositive(Input::Segment("thigh")))
    );
    let mut a = subject::anthropometry::<f64>().expect("anthropometry");
    a.forearm.com = 1.5;
    assert_eq!(
        sagittal::model(&a, Side::Left).err(),
        Some(Error::OutOfRange(Input::Segment("forearm")))
    );
    let mut a = subject::anthropometry::<f64>().expect("anthropometry");
    a.foot_half_width = 0.0;
    assert_eq!(
        whole_body::model(&a).err(),
        Some(Error::NotPositive(Input::Geometry("foot half width")))
    );
    let model = subject::whole_body::<f64>().expect("model");
    let mut parts = model.parts();
    parts.links[4].mass = -0.5;
    assert_eq!(
        BodyModel::new(parts).err(),
        Some(Error::Negative(Input::LinkMass(4)))
    );
    let mut parts = model.parts();
    parts.joints[7].axis = Vector3::zeros();
    assert_eq!(
        BodyModel::new(parts).err(),
        Some(Error::OutOfRange(Input::JointAxis(7)))
    );
    let mut parts = model.parts();
    parts.joints[3].parent = LinkId::Joint(5);
    assert_eq!(
        BodyModel::new(parts).err(),
        Some(Error::OutOfRange(Input::JointParent(3)))
    );
    let mut parts = model.parts();
    parts.base.mass = 0.0;
    parts.links.iter_mut().for_each(|l| l.mass = 0.0);
    assert_eq!(
        BodyModel::new(parts).err(),
        Some(Error::NotPositive(Input::BodyMass))
    );
}

#[test]
fn loads_name_the_bad_field() {
    let model = subject::sagittal::<f64>().expect("model");
    let env = Environment::default();
    let kin = Kinematics::compute(&model, &Posture::zero()).expect("posture");
    assert_eq!(
        Tool::new(-3.4, Vector3::zeros()).err(),
        Some(Error::Negative(Input::ToolMass))
    );
    assert_eq!(
        Tool::new(3.4, Vector3::new(0.0, f64::NAN, 0.0)).err(),
        Some(Error::NotFinite(Input::ToolCom))
    );
    // Finite but absurd (issue 18, 2): a 1e308 kg tool gave Ok with NaN
    // overloading torques; a tool CoM 1e3 m from the grip is no tool.
    assert_eq!(
        Tool::new(1e308, Vector3::zeros()).err(),
        Some(Error::OutOfRange(Input::ToolMass))
    );
    assert_eq!(
        Tool::new(3.4, Vector3::new(0.0, 1e3, 0.0)).err(),
        Some(Error::OutOfRange(Input::ToolCom))
    );
    assert!(Tool::new(ergo_core::observe::load::MAX_TOOL_MASS, Vector3::zeros()).is_ok());
    let tool = Tool::new(3.4, Vector3::zeros()).expect("tool");
    // The sagittal model has only the right hand and the right foot.
    assert_eq!(
        HandLoads::tool(&kin, Side::Left, &tool, &env).err(),
        Some(Error::MissingHand(Side::Left))
    );
    assert_eq!(
        HandLoads::shared_tool(&kin, Side::Right, &tool, [0.3, 0.3], &env).err(),
        Some(Error::OutOfRange(Input::HandGains))
    );
    let bad = Wrench {
        force: Vector3::new(f64::INFINITY, 0.0, 0.0),
        moment: Vector3::zeros(),
    };
    assert_eq!(
        HandLoads::none().with_wrench(&kin, Side::Right, bad).err(),
        Some(Error::NotFinite(Input::HandForce))
    );
    let sesc = Sesc::from_model(&model);
    let loads = HandLoads::tool(&kin, Side::Right, &tool, &env).expect("loads");
    let zero = Vector3::zeros();
    assert_eq!(
        overloading_torques(&kin, &sesc, &loads, Stance::Single(Side::Left), &zero, &env).err(),
        Some(Error::MissingFoot(Side::Left))
    );
    assert_eq!(
        overloading_torques(&kin, &sesc, &loads, Stance::Double, &zero, &env).err(),
        Some(Error::MissingFoot(Side::Left))
    );
    let falling = Vector3::new(0.0, 0.0, -9.81);
    assert_eq!(
        overloading_torques(
            &kin,
            &sesc,
            &loads,
            Stance::Single(Side::Right),
            &falling,
            &env
        )
        .err(),
        Some(Error::NoSupport)
    );
    let lift = Wrench::force(Vector3::new(0.0, 0.0, 2000.0));
    let pulled = HandLoads::none()
        .with_wrench(&kin, Side::Right, lift)
        .expect("wrench");
    assert_eq!(
        overloading_torques(
            &kin,
            &sesc,
            &pulled,
            Stance::Single(Side::Right),
            &zero,
            &env
        )
        .err(),
        Some(Error::NoSupport)
    );
    assert_eq!(
        Environment::new(0.0, 0.0).err(),
        Some(Error::NotPositive(Input::Gravity))
    );
    assert_eq!(
        cop(&Vector3::new(0.0, f64::NAN, 1.0), &zero, &env).err(),
        Some(Error::NotFinite(Input::Com))
    );
    let mut nan_sesc = sesc;
    nan_sesc.links[2].x = f64::NAN;
    assert_eq!(
        overloading_torques(
            &kin,
            &nan_sesc,
            &loads,
            Stance::Single(Side::Right),
            &zero,
            &env
        )
        .err(),
        Some(Error::NotFinite(Input::SescParameters))
    );
}

fn any_posture<const N: usize>() -> impl Strategy<Value = Posture<f64, N>> {
    (
        prop::array::uniform3(any::<f64>()),
        prop::array::uniform4(any::<f64>()),
        prop::collection::vec(any::<f64>(), N),
    )
        .prop_map(|(p, q, a)| Posture {
            position: Vector3::from(p),
            orientation: UnitQuaternion::new_unchecked(Quaternion::new(q[0], q[1], q[2], q[3])),
            q: SVector::from_iterator(a),
        })
}

/// Either a plausible or an arbitrary float, so that both the error paths
/// and the computing paths see wild values.
fn float() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>(),
        -10.0..10.0f64,
        Just(0.0),
        Just(f64::NAN),
        Just(f64::INFINITY)
    ]
}

fn vec3() -> impl Strategy<Value = Vector3<f64>> {
    prop::array::uniform3(float()).prop_map(Vector3::from)
}

fn exercise<const N: usize>(
    model: &BodyModel<f64, N>,
    p: &Posture<f64, N>,
    f: &[f64],
    v: &[Vector3<f64>],
) {
    let env = Environment::new(f[0], f[1]).unwrap_or_default();
    let Ok(kin) = Kinematics::compute(model, p) else {
        return;
    };
    let mut jac = Jacobian::zeros();
    for s in Side::BOTH {
        let _ = kin.hand_jacobian(s, &mut jac);
        let _ = kin.heel_toe(s);
    }
    let _ = kin.com_jacobian();
    let _ = kin.jacobian(LinkId::Joint(f[2].abs() as usize), &v[0], &mut jac);
    let _ = kin.static_torques(
        &env,
        &[(
            LinkId::Base,
            v[1],
            Wrench {
                force: v[2],
                moment: v[3],
            },
        )],
    );
    let sesc = Sesc::from_model(model);
    let mut loads = HandLoads::none();
    if let Ok(tool) = Tool::new(f[3], v[4]) {
        let _ = sesc.with_tool(model, Side::Right, &tool);
        if let Ok(l) = HandLoads::shared_tool(&kin, Side::Right, &tool, [f[4], f[5]], &env) {
            loads = l;
        }
        if let Ok(l) = HandLoads::tool(&kin, Side::Right, &tool, &env) {
            loads = l;
        }
    }
    if let Ok(l) = loads.with_wrench(
        &kin,
        Side::Left,
        Wrench {
            force: v[5],
            moment: v[6],
        },
    ) {
        loads = l;
    }
    for stance in [
        Stance::Single(Side::Left),
        Stance::Single(Side::Right),
        Stance::Double,
    ] {
        if let Ok(ov) = overloading_torques(&kin, &sesc, &loads, stance, &v[7], &env) {
            let _ = joint_torques(&kin, &ov.with, &loads, &env);
        }
        let _ = GroundReaction::balancing(&kin, &v[8], &v[7], &loads, stance, &env);
        if let Ok(poly) = SupportPolygon::<f64>::of_feet(&kin, stance) {
            let _ = poly.signed_distance(&v[9].xy());
            let _ = poly.half_planes();
        }
    }
    let _ = cop(&v[8], &v[7], &env);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn arbitrary_floats_never_panic_sagittal(p in any_posture::<5>(), f in prop::collection::vec(float(), 6), v in prop::collection::vec(vec3(), 10)) {
        exercise(&subject::sagittal::<f64>().expect("model"), &p, &f, &v);
    }

    #[test]
    fn arbitrary_floats_never_panic_whole_body(p in any_posture::<23>(), f in prop::collection::vec(float(), 6), v in prop::collection::vec(vec3(), 10)) {
        exercise(&subject::whole_body::<f64>().expect("model"), &p, &f, &v);
    }

    #[test]
    fn arbitrary_anthropometry_never_panics(mass in float(), stature in float(), over in prop::collection::vec(float(), 4)) {
        if let Ok(mut a) = Anthropometry::<f64>::de_leva(Sex::Female, mass, stature) {
            a.thigh.com = over[0];
            a.head.length = over[1];
            a.heel_to_ankle = over[2];
            a.shoulder_half_spacing = over[3];
            let _ = whole_body::model(&a);
            let _ = sagittal::model(&a, Side::Left);
        }
    }

    #[test]
    fn arbitrary_calibration_and_filter_input_never_panics(p in any_posture::<5>(), cops in prop::collection::vec(prop::array::uniform2(float()), 1..30), rate in float(), samples in prop::collection::vec(vec3(), 1..20)) {
        let model = subject::sagittal::<f64>().expect("model");
        let sel = Selection::<12>::structural(&model, [true, false, true]).expect("selection");
        let mut id = SescIdentification::new(sel, Sesc::from_model(&model)).expect("id");
        if let Ok(kin) = Kinematics::compute(&model, &p) {
            for c in &cops {
                let _ = id.add_pose(&kin, &Vector2::from(*c));
            }
        }
        let _ = id.solve(&RankSettings::default());
        if let Ok(mut f) = ComFilter::new(KalmanSettings::new(rate)) {
            for s in &samples {
                let _ = f.step(s);
                f.predict();
            }
        }
        let pts: Vec<Vector2<f64>> = samples.iter().map(|s| s.xy()).collect();
        let _ = SupportPolygon::<f64>::hull(&pts[..pts.len().min(8)]);
    }
}

mod capacity {
    use super::float;
    use ergo_core::assess::fatigue::{Fatigue, FatigueParams, calibrate};
    use ergo_core::assess::manipulability::Manipulability;
    use ergo_core::assess::muscle::{ArmMuscles, muscular_manipulability};
    use ergo_core::assess::workspace::{ArmRange, CapacityMap, scan};
    use ergo_core::body::Side;
    use ergo_core::body::kinematics::{Kinematics, Posture};
    use ergo_tests::subject;
    use nalgebra::{SMatrix, SVector};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        #[test]
        fn arbitrary_floats_never_panic(v in prop::collection::vec(float(), 42), q in prop::array::uniform4(float())) {
            let j = SMatrix::<f64, 6, 7>::from_iterator(v.iter().copied());
            if let Ok(m) = Manipulability::of(&j) {
                let d = SVector::<f64, 6>::from_iterator(v.iter().copied().skip(30));
                let _ = m.velocity_radius(&d);
                let _ = m.force_radius(&d);
                let _ = m.force_semi_axes();
                let _ = m.scalar();
            }
            let model = subject::arm::<f64>().expect("model");
            let mut muscles = ArmMuscles::mobl().expect("muscles");
            muscles.muscles[(v[0].abs() as usize) % 10].max_force = v[1];
            muscles.reference[2] = v[2];
            if let Ok(kin) = Kinematics::compute(&model, &Posture::new(nalgebra::Vector3::zeros(), SVector::from(q))) {
                let _ = muscular_manipulability(&kin, Side::Right, [0, 1, 2, 3], &muscles);
                let _ = muscles.forces(&SVector::from(q), &SVector::from_iterator(v.iter().copied().skip(10)));
                let _ = kin.hand_force_torques(&ergo_core::body::environment::Environment::default(), Side::Right, &nalgebra::Vector3::new(v[3], v[4], v[5]));
            }
            let mut kin = Kinematics::new(&model);
            let mut range = ArmRange::sampled();
            range.lower[0] = v[6];
            range.upper[3] = v[7];
            let grid = [2, 2, 2, 2 + (v[8].abs() as usize % 3)];
            let mut table = vec![0.0; grid.iter().product()];
            if let Ok(s) = scan(&mut kin, &Posture::zero(), Side::Right, [0, 1, 2, 3], &muscles, &range, &grid, &mut table)
                && let Ok(map) = CapacityMap::new(&table, range, grid, s.max) {
                let _ = map.normalized(&SVector::from(q));
            }
            let caps = SVector::<f64, 4>::from_iterator(v.iter().copied().skip(12));
            let ths = SVector::<f64, 4>::from_iterator(v.iter().copied().skip(16));
            if let Ok(p) = FatigueParams::with_recovery(caps, ths, v[20]) {
                let mut f = Fatigue::<f64, 4>::rested();
                let _ = f.step(&p, &SVector::from(q), v[21]);
                let _ = p.endurance((v[22].abs() as usize) % 5, v[23], v[24], v[25]);
            }
            let _ = calibrate(&[(v[26], v[27]), (v[28], v[29])]);
        }
    }
}

#[test]
fn posture_optimiser_names_bad_settings_and_problems() {
    use ergo_core::assess::muscle::ArmMuscles;
    use ergo_core::body::Side;
    use ergo_core::decide::optimal_posture::{
        ArmCapacity, CapacityTerm, Optimizer, PartBox, Problem, Settings, Start, TorqueLimits,
    };
    use ergo_core::observe::cop::Stance;
    use ergo_core::observe::load::Tool;
    use ergo_core::observe::sesc::Sesc;
    let bad = |s: Settings<f64>| Optimizer::<f64, 5, 8>::new(s).err();
    assert_eq!(
        bad(Settings {
            trust_radius: f64::NAN,
            ..Settings::default()
        }),
        Some(Error::OutOfRange(Input::Optimiser("trust_radius")))
    );
    assert_eq!(
        bad(Settings {
            max_iterations: 0,
            ..Settings::default()
        }),
        Some(Error::OutOfRange(Input::Optimiser("max_iterations")))
    );
    assert_eq!(
        bad(Settings {
            max_penalty: -1.0,
            ..Settings::default()
        }),
        Some(Error::OutOfRange(Input::Optimiser("max_penalty")))
    );

    let model = subject::sagittal::<f64>().expect("model");
    let arm = subject::arm::<f64>().expect("arm");
    let muscles = ArmMuscles::mobl().expect("muscles");
    let sesc = Sesc::from_model(&model);
    let tool = Tool::new(3.4, Vector3::zeros()).expect("tool");
    let base = Problem::new(
        &model,
        &sesc,
        Side::Right,
        tool,
        Stance::Single(Side::Right),
        TorqueLimits::sagittal(),
    );
    let start = Posture::new(
        Vector3::new(0.0, 0.0, 0.9),
        SVector::from([0.1, 0.2, 0.1, 0.8, 1.2]),
    );
    let mut opt = Optimizer::<f64, 5, 8>::new(Settings::default()).expect("optimiser");
    let mut run = |p: &Problem<'_, f64, 5>, s: &Posture<f64, 5>| opt.solve(p, s, Start::Cold).err();

    let mut p = base;
    p.lower[2] = 1.0;
    p.upper[2] = 0.5;
    assert_eq!(
        run(&p, &start),
        Some(Error::OutOfRange(Input::JointAngle(2)))
    );
    let mut p = base;
    p.upper[4] = f64::NAN;
    assert_eq!(
        run(&p, &start),
        Some(Error::NotFinite(Input::JointAngle(4)))
    );
    let mut p = base;
    p.limits.negative[1] = 0.0;
    assert_eq!(run(&p, &start), Some(Error::NotPositive(Input::Torque(1))));
    let mut p = base;
    p.cop_margin = -0.01;
    assert_eq!(
        run(&p, &start),
        Some(Error::OutOfRange(Input::Optimiser("cop_margin")))
    );
    let mut p = base;
    p.part_box = Some(PartBox {
        lower: Vector3::new(1.0, 0.0, 0.0),
        upper: Vector3::new(0.0, 1.0, 1.0),
    });
    assert_eq!(
        run(&p, &start),
        Some(Error::OutOfRange(Input::Optimiser("part_box")))
    );
    let mut p = base;
    p.capacity = Some(ArmCapacity {
        model: &arm,
        muscles: &muscles,
        joints: ArmCapacity::<f64>::SAGITTAL,
        max: 0.0,
        term: CapacityTerm::AtLeast(0.8),
    });
    assert_eq!(
        run(&p, &start),
        Some(Error::NotPositive(Input::Optimiser("capacity max")))
    );
    let mut p = base;
    p.capacity = Some(ArmCapacity {
        model: &arm,
        muscles: &muscles,
        joints: [Some(7), None, None, Some(4)],
        max: 0.1,
        term: CapacityTerm::AtLeast(0.8),
    });
    assert_eq!(
        run(&p, &start),
        Some(Error::OutOfRange(Input::Optimiser("capacity joints")))
    );
    let seeds = [SVector::from([0.0, f64::INFINITY, 0.0, 0.0, 0.0])];
    let mut p = base;
    p.seeds = &seeds;
    assert_eq!(
        run(&p, &start),
        Some(Error::NotFinite(Input::JointAngle(1)))
    );
    let mut s = start;
    s.q[3] = f64::NAN;
    assert_eq!(run(&base, &s), Some(Error::NotFinite(Input::JointAngle(3))));
    // Too few QP rows for the problem: a capacity error, not a panic.
    let mut small = Optimizer::<f64, 5, 3>::new(Settings::default()).expect("optimiser");
    assert_eq!(
        small.solve(&base, &start, Start::Cold).err(),
        Some(Error::Capacity { capacity: 3 })
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Arbitrary start postures and joint bounds: the optimiser ends in a
    /// status or an error, never a panic, and a feasible claim holds.
    #[test]
    fn posture_optimiser_never_panics(q in proptest::array::uniform5(-4.0f64..4.0), width in 0.0f64..2.0, margin in 0.0f64..0.3) {
        use ergo_core::observe::cop::Stance;
        use ergo_core::observe::load::Tool;
        use ergo_core::body::Side;
        use ergo_core::decide::optimal_posture::{Optimizer, Problem, Settings, Start, TorqueLimits};
        use ergo_core::observe::sesc::Sesc;
        let model = subject::sagittal::<f64>().expect("model");
        let sesc = Sesc::from_model(&model);
        let tool = Tool::new(3.4, Vector3::zeros()).expect("tool");
        let mut p = Problem::new(&model, &sesc, Side::Right, tool, Stance::Single(Side::Right), TorqueLimits::sagittal());
        p.lower = SVector::repeat(-width);
        p.upper = SVector::repeat(width);
        p.cop_margin = margin;
        let start = Posture::standing(&model, Side::Right, &SVector::from(q)).expect("start");
        let mut opt = Optimizer::<f64, 5, 8>::new(Settings::default()).expect("optimiser");
        if let Ok(s) = opt.solve(&p, &start, Start::Cold)
            && s.info.feasible
        {
            prop_assert!(opt.violated().next().is_none());
            let inside = s.posture.q.iter().zip(p.lower.iter().zip(p.upper.iter()));
            prop_assert!(inside.into_iter().all(|(q, (l, u))| *q >= *l - 1e-12 && *q <= *u + 1e-12));
        }
    }
}

#[test]
fn a_jacobian_whose_decomposition_overflows_is_refused() {
    // Issue 18, 2: entries near 1e160 gave infinite singular values.
    let j = nalgebra::SMatrix::<f64, 3, 4>::from_fn(|i, k| 1e160 * (1.0 + (i + 2 * k) as f64));
    assert_eq!(
        ergo_core::assess::manipulability::Manipulability::of(&j).err(),
        Some(Error::OutOfRange(Input::Jacobian))
    );
    // Large but representable: decomposed, finite.
    let m = ergo_core::assess::manipulability::Manipulability::of(&(j * 1e-100)).expect("svd");
    assert!(m.singular_values().iter().all(|s| s.is_finite()));
}
