//! Mathematical invariants of the observation layer (proptest, f64).

use ergo_core::body::Side;
use ergo_core::body::environment::Environment;
use ergo_core::body::kinematics::{Jacobian, Kinematics, Posture};
use ergo_core::body::model::{BodyModel, LinkId};
use ergo_core::body::presets::{sagittal, whole_body};
use ergo_core::observe::cop::{GroundReaction, Stance, cop};
use ergo_core::observe::load::{HandLoads, Tool};
use ergo_core::observe::overloading::overloading_torques;
use ergo_core::observe::sesc::Sesc;
use ergo_tests::subject;
use nalgebra::{Matrix3, Quaternion, SVector, UnitQuaternion, Vector3};
use proptest::prelude::*;

type Sag = BodyModel<f64, { sagittal::JOINTS }>;
type Whole = BodyModel<f64, { whole_body::JOINTS }>;

fn sag() -> Sag {
    subject::sagittal().expect("model")
}
fn whole() -> Whole {
    subject::whole_body().expect("model")
}

fn posture<const N: usize>() -> impl Strategy<Value = Posture<f64, N>> {
    (
        prop::array::uniform3(-2.0..2.0f64),
        prop::array::uniform4(-1.0..1.0f64),
        prop::collection::vec(-3.0..3.0f64, N),
    )
        .prop_filter("quaternion norm", |(_, q, _)| {
            q.iter().map(|x| x * x).sum::<f64>() > 0.01
        })
        .prop_map(|(p, q, angles)| Posture {
            position: Vector3::from(p),
            orientation: UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])),
            q: SVector::from_iterator(angles),
        })
}

/// A rotation vector ω with `exp([ω]×) ≈ a bᵀ` for nearby rotations.
fn vee(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Vector3<f64> {
    let d = a * b.transpose();
    Vector3::new(
        d[(2, 1)] - d[(1, 2)],
        d[(0, 2)] - d[(2, 0)],
        d[(1, 0)] - d[(0, 1)],
    ) * 0.5
}

/// Central differences of a function of the posture along every
/// generalised velocity: base linear (world), base angular (world), joints.
fn fd_columns<const N: usize, F>(p: &Posture<f64, N>, mut f: F) -> Vec<Vec<f64>>
where
    F: FnMut(&Posture<f64, N>, &Posture<f64, N>, f64) -> Vec<f64>,
{
    let h = 1e-6;
    let mut cols = Vec::new();
    for k in 0..6 + N {
        let (mut plus, mut minus) = (*p, *p);
        if k < 3 {
            plus.position[k] += h;
            minus.position[k] -= h;
        } else if k < 6 {
            let axis = nalgebra::Unit::new_normalize(Vector3::ith(k - 3, 1.0));
            plus.orientation = UnitQuaternion::from_axis_angle(&axis, h) * p.orientation;
            minus.orientation = UnitQuaternion::from_axis_angle(&axis, -h) * p.orientation;
        } else {
            plus.q[k - 6] += h;
            minus.q[k - 6] -= h;
        }
        cols.push(f(&plus, &minus, 2.0 * h));
    }
    cols
}

fn check_jacobians<const N: usize>(
    model: &BodyModel<f64, N>,
    p: &Posture<f64, N>,
    link: LinkId,
    local: Vector3<f64>,
) {
    let kin = Kinematics::compute(model, p).expect("posture");
    let at = kin.point(link, &local).expect("link");
    let mut jac = Jacobian::zeros();
    kin.jacobian(link, &at, &mut jac).expect("link");
    let cols = fd_columns(p, |a, b, d| {
        let (ka, kb) = (
            Kinematics::compute(model, a).expect("a"),
            Kinematics::compute(model, b).expect("b"),
        );
        let dp = (ka.point(link, &local).expect("a") - kb.point(link, &local).expect("b")) / d;
        let dw = vee(
            &ka.rotation(link).expect("a"),
            &kb.rotation(link).expect("b"),
        ) / d;
        dp.iter().chain(dw.iter()).copied().collect()
    });
    for (k, col) in cols.iter().enumerate() {
        for (r, fd) in col.iter().enumerate() {
            let j = if k < 6 {
                jac.base[(r, k)]
            } else {
                jac.joints[(r, k - 6)]
            };
            assert!((j - fd).abs() < 1e-6, "column {k} row {r}: {j} vs {fd}");
        }
    }
    let jc = kin.com_jacobian();
    let cols = fd_columns(p, |a, b, d| {
        let (ka, kb) = (
            Kinematics::compute(model, a).expect("a"),
            Kinematics::compute(model, b).expect("b"),
        );
        ((ka.com() - kb.com()) / d).iter().copied().collect()
    });
    let env = Environment::default();
    let g = kin.gravity(&env);
    let weight = model.total_mass() * env.gravity();
    for (k, col) in cols.iter().enumerate() {
        for (r, fd) in col.iter().enumerate() {
            let j = if k < 6 {
                jc.base[(r, k)]
            } else {
                jc.joints[(r, k - 6)]
            };
            assert!((j - fd).abs() < 1e-6, "CoM column {k} row {r}: {j} vs {fd}");
        }
        // G = ∂V/∂q with V = M g C_Mz.
        let gk = if k < 6 { g.base[k] } else { g.joints[k - 6] };
        assert!(
            (gk - weight * col[2]).abs() < 1e-4,
            "gravity {k}: {gk} vs {}",
            weight * col[2]
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn jacobians_match_finite_differences_sagittal(p in posture::<5>(), i in 0usize..5, local in prop::array::uniform3(-0.3..0.3f64)) {
        check_jacobians(&sag(), &p, LinkId::Joint(i), Vector3::from(local));
    }

    #[test]
    fn jacobians_match_finite_differences_whole_body(p in posture::<23>(), i in 0usize..24, local in prop::array::uniform3(-0.3..0.3f64)) {
        let link = if i == 23 { LinkId::Base } else { LinkId::Joint(i) };
        check_jacobians(&whole(), &p, link, Vector3::from(local));
    }

    #[test]
    fn sesc_of_the_mass_distribution_is_the_direct_com(p in posture::<23>(), ps in posture::<5>()) {
        let (w, s) = (whole(), sag());
        let kin = Kinematics::compute(&w, &p).expect("posture");
        prop_assert!((Sesc::from_model(&w).com(&kin) - kin.com()).norm() < 1e-12);
        let kin = Kinematics::compute(&s, &ps).expect("posture");
        prop_assert!((Sesc::from_model(&s).com(&kin) - kin.com()).norm() < 1e-12);
    }

    #[test]
    fn tool_extended_sesc_is_the_com_of_body_and_tool(p in posture::<23>(), mass in 0.0..10.0f64, com in prop::array::uniform3(-0.2..0.2f64), left in any::<bool>()) {
        let model = whole();
        let side = if left { Side::Left } else { Side::Right };
        let kin = Kinematics::compute(&model, &p).expect("posture");
        let tool = Tool::new(mass, Vector3::from(com)).expect("tool");
        let bar = Sesc::from_model(&model).with_tool(&model, side, &tool).expect("eq. 4");
        let hand = model.hand(side).expect("hand");
        let tool_at = kin.hand(side).expect("hand") + kin.rotation(hand.link).expect("link") * tool.com();
        let m = model.total_mass();
        let direct = (kin.com() * m + tool_at * mass) / (m + mass);
        prop_assert!((bar.com(&kin) - direct).norm() < 1e-12);
        // eq. 1 on the tool-extended CoM is the CoP of the balancing ground reaction.
        let env = Environment::default();
        let zero = Vector3::zeros();
        let loads = HandLoads::tool(&kin, side, &tool, &env).expect("loads");
        let reaction = GroundReaction::balancing(&kin, &kin.com(), &zero, &loads, Stance::Double, &env).expect("reaction");
        let c = cop(&bar.com(&kin), &zero, &env).expect("cop");
        prop_assert!((reaction.cop.xy() - c).norm() < 1e-10);
    }

    #[test]
    fn static_cop_is_the_ground_projection_of_the_com(p in posture::<23>(), ground in -1.0..1.0f64) {
        let model = whole();
        let env = Environment::new(9.81, ground).expect("env");
        let kin = Kinematics::compute(&model, &p).expect("posture");
        let zero = Vector3::zeros();
        let c = cop(&kin.com(), &zero, &env).expect("cop");
        prop_assert!((c - kin.com().xy()).norm() < 1e-12);
        let r = GroundReaction::balancing(&kin, &kin.com(), &zero, &HandLoads::none(), Stance::Double, &env).expect("reaction");
        prop_assert!((r.cop.xy() - kin.com().xy()).norm() < 1e-12);
        prop_assert!((r.cop.z - ground).abs() < 1e-12);
    }

    #[test]
    fn dynamic_cop_of_the_reaction_is_eq_1(p in posture::<23>(), acc in prop::array::uniform3(-3.0..3.0f64)) {
        let model = whole();
        let env = Environment::default();
        let kin = Kinematics::compute(&model, &p).expect("posture");
        let acc = Vector3::from(acc);
        let c = cop(&kin.com(), &acc, &env).expect("cop");
        let r = GroundReaction::balancing(&kin, &kin.com(), &acc, &HandLoads::none(), Stance::Single(Side::Left), &env).expect("reaction");
        prop_assert!((r.cop.xy() - c).norm() < 1e-10);
    }

    #[test]
    fn overloading_vanishes_with_the_tool_mass(p in posture::<5>(), mass in 0.1..10.0f64, com in prop::array::uniform3(-0.2..0.2f64)) {
        let model = sag();
        let env = Environment::default();
        let kin = Kinematics::compute(&model, &p).expect("posture");
        let sesc = Sesc::from_model(&model);
        let zero = Vector3::zeros();
        let delta = |m: f64| {
            let tool = Tool::new(m, Vector3::from(com)).expect("tool");
            let loads = HandLoads::tool(&kin, Side::Right, &tool, &env).expect("loads");
            overloading_torques(&kin, &sesc, &loads, Stance::Single(Side::Right), &zero, &env).expect("ΔΓ").torques
        };
        prop_assert!(delta(0.0).norm() < 1e-12);
        // Single support: ΔΓ is linear in the tool mass.
        let (full, small) = (delta(mass), delta(mass * 1e-3));
        prop_assert!((small * 1e3 - full).norm() <= 1e-7 * (1.0 + full.norm()));
    }
}
