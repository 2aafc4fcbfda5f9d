//! Overloading joint torques against Pinocchio, computed "the physical way":
//! the static torques of the chain re-rooted at the supporting foot, with and
//! without the hand loads (`tests/refgen/pinocchio_ref.py`). For double
//! support the reference is balance: the feet's reactions, gravity and the
//! hand loads sum to zero; and where ergo's ζ rule puts the whole reaction on
//! one foot, ergo must reproduce that foot's single-support reference.

use ergo_core::Real;
use ergo_core::body::Side;
use ergo_core::body::environment::Environment;
use ergo_core::body::kinematics::{Kinematics, Wrench};
use ergo_core::body::model::BodyModel;
use ergo_core::observe::cop::Stance;
use ergo_core::observe::load::{HandLoads, Tool};
use ergo_core::observe::overloading::{joint_torques, overloading_torques};
use ergo_core::observe::sesc::Sesc;
use ergo_tests::oracle::{LoadSpec, PinocchioFile, assert_close, f64_of, load, side, vec3};
use ergo_tests::subject;
use nalgebra::Vector3;

fn loads<T: Real, const N: usize>(
    kin: &Kinematics<'_, T, N>,
    spec: &LoadSpec,
    env: &Environment<T>,
) -> HandLoads<T> {
    let mut l = match &spec.tool {
        Some(t) => {
            let tool = Tool::new(ergo_core::real(t.mass), vec3(&t.com)).expect("tool");
            let eta = t.eta.map(ergo_core::real);
            HandLoads::shared_tool(kin, side(&t.hand), &tool, eta, env).expect("tool load")
        }
        None => HandLoads::none(),
    };
    for w in &spec.wrenches {
        let wrench = Wrench {
            force: vec3(&w.force),
            moment: vec3(&w.moment),
        };
        l = l.with_wrench(kin, side(&w.side), wrench).expect("wrench");
    }
    l
}

fn v<T: Real>(x: impl IntoIterator<Item = T>) -> Vec<f64> {
    x.into_iter().map(f64_of).collect()
}

/// Returns how many double-support cases reduced to a single-support limit.
fn check<T: Real, const N: usize>(model: &BodyModel<T, N>, file: &str, tol: f64) -> usize {
    let data: PinocchioFile = load(file);
    let env = Environment::new(ergo_core::real(data.gravity), T::zero()).expect("env");
    let sesc = Sesc::from_model(model);
    let zero = Vector3::zeros();
    let mut limits = 0;
    for (k, p) in data.postures.iter().enumerate() {
        let kin = Kinematics::compute(model, &p.posture::<T, N>()).expect("posture");
        for (c, case) in p.overloading.iter().enumerate() {
            let hl = loads(&kin, &case.load, &env);
            let what = |s: &str| format!("posture {k} case {c} {s}");
            for (stance, want) in &case.single_support {
                let st = Stance::Single(side(stance));
                let ov =
                    overloading_torques(&kin, &sesc, &hl, st, &zero, &env).expect("overloading");
                let wo = joint_torques(&kin, &ov.without, &HandLoads::none(), &env).expect("wo");
                let wt = joint_torques(&kin, &ov.with, &hl, &env).expect("wt");
                assert_close(
                    &what("delta"),
                    &v(ov.torques.iter().copied()),
                    &want.delta,
                    tol,
                );
                assert_close(
                    &what("without"),
                    &v(wo.joints.iter().copied()),
                    &want.without,
                    tol,
                );
                assert_close(
                    &what("with"),
                    &v(wt.joints.iter().copied()),
                    &want.with,
                    tol,
                );
                let scale = want.without.iter().fold(1.0f64, |m, x| m.max(x.abs()));
                for g in [&wo, &wt] {
                    assert_close(
                        &what("balance"),
                        &v(g.base.iter().copied()),
                        &[0.0; 6],
                        tol * scale,
                    );
                }
            }
            if case.single_support.len() < 2 {
                continue;
            }
            let ov =
                overloading_torques(&kin, &sesc, &hl, Stance::Double, &zero, &env).expect("double");
            let wo = joint_torques(&kin, &ov.without, &HandLoads::none(), &env).expect("wo");
            let wt = joint_torques(&kin, &ov.with, &hl, &env).expect("wt");
            let scale = f64_of(model.total_mass() * env.gravity());
            for g in [&wo, &wt] {
                assert_close(
                    &what("double balance"),
                    &v(g.base.iter().copied()),
                    &[0.0; 6],
                    tol * scale,
                );
            }
            let diff: Vec<f64> = v(wt.joints.iter().zip(wo.joints.iter()).map(|(a, b)| *a - *b));
            assert_close(
                &what("double delta = wt - wo"),
                &v(ov.torques.iter().copied()),
                &diff,
                tol * scale,
            );
            for s in Side::BOTH {
                let full = |r: &ergo_core::observe::cop::GroundReaction<T>| {
                    r.feet[s.index()].is_some_and(|f| f.share == T::one())
                };
                if full(&ov.without) && full(&ov.with) {
                    let name = ["left", "right"][s.index()];
                    let want = &case.single_support[name];
                    assert_close(
                        &what("double-support limit"),
                        &v(ov.torques.iter().copied()),
                        &want.delta,
                        tol,
                    );
                    limits += 1;
                }
            }
        }
    }
    limits
}

#[test]
fn sagittal_f64() {
    check(
        &subject::sagittal::<f64>().expect("model"),
        "pinocchio/sagittal.json",
        1e-9,
    );
}

#[test]
fn sagittal_f32() {
    check(
        &subject::sagittal::<f32>().expect("model"),
        "pinocchio/sagittal.json",
        1e-4,
    );
}

#[test]
fn whole_body_f64() {
    let limits = check(
        &subject::whole_body::<f64>().expect("model"),
        "pinocchio/whole_body.json",
        1e-9,
    );
    assert!(
        limits >= 10,
        "only {limits} double-support cases reached a single-support limit"
    );
}

#[test]
fn whole_body_f32() {
    check(
        &subject::whole_body::<f32>().expect("model"),
        "pinocchio/whole_body.json",
        1e-4,
    );
}
