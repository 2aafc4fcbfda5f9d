//! Kinematics against Pinocchio (`tests/data/pinocchio/*.json`, written by
//! `tests/refgen/pinocchio_ref.py`): joint frames, contact frames, their
//! Jacobians, the CoM and its Jacobian, gravity torques and static torques
//! under a hand wrench, for 60 random postures of each preset, in f64
//! (≤ 1e-9 norm-wise relative) and f32 (≤ 1e-4).

use ergo_core::Real;
use ergo_core::body::environment::Environment;
use ergo_core::body::kinematics::{GeneralizedForce, Jacobian, Kinematics, Wrench};
use ergo_core::body::model::BodyModel;
use ergo_tests::oracle::{PinocchioFile, assert_close, f64_of, load, side, vec3};
use ergo_tests::subject;

fn flat<T: Real>(it: impl IntoIterator<Item = T>) -> Vec<f64> {
    it.into_iter().map(f64_of).collect()
}

fn jacobian_rows<T: Real, const N: usize>(j: &Jacobian<T, N>) -> Vec<f64> {
    (0..6)
        .flat_map(|r| {
            (0..6)
                .map(move |c| j.base[(r, c)])
                .chain((0..N).map(move |c| j.joints[(r, c)]))
        })
        .map(f64_of)
        .collect()
}

fn force_vec<T: Real, const N: usize>(g: &GeneralizedForce<T, N>) -> Vec<f64> {
    flat(g.base.iter().chain(g.joints.iter()).copied())
}

fn check<T: Real, const N: usize>(model: &BodyModel<T, N>, file: &str, tol: f64) {
    let data: PinocchioFile = load(file);
    let env = Environment::new(ergo_core::real(data.gravity), T::zero()).expect("gravity");
    assert!(data.postures.len() >= 50);
    for (k, p) in data.postures.iter().enumerate() {
        let kin = Kinematics::compute(model, &p.posture::<T, N>()).expect("posture");
        for i in 0..N {
            let id = ergo_core::body::model::LinkId::Joint(i);
            let o = kin.origin(id).expect("link");
            assert_close(
                &format!("posture {k} origin {i}"),
                &flat(o.iter().copied()),
                &p.joint_origins[i],
                tol,
            );
            let r = kin.rotation(id).expect("link");
            let rows: Vec<f64> = (0..3)
                .flat_map(|a| (0..3).map(move |b| r[(a, b)]))
                .map(f64_of)
                .collect();
            assert_close(
                &format!("posture {k} rotation {i}"),
                &rows,
                &p.joint_rotations[i],
                tol,
            );
        }
        for (name, want) in &p.frames {
            let (kind, s) = name.split_once('_').expect("frame name");
            let s = side(s);
            let mut jac = Jacobian::zeros();
            let at = match kind {
                "hand" => {
                    kin.hand_jacobian(s, &mut jac).expect("hand");
                    kin.hand(s).expect("hand")
                }
                "heel" | "toe" => {
                    let (heel, toe) = kin.heel_toe(s).expect("foot");
                    let at = if kind == "heel" { heel } else { toe };
                    let link = model.foot(s).expect("foot").link;
                    kin.jacobian(link, &at, &mut jac).expect("link");
                    at
                }
                other => panic!("unknown frame {other}"),
            };
            assert_close(
                &format!("posture {k} frame {name}"),
                &flat(at.iter().copied()),
                want,
                tol,
            );
            let want_j: Vec<f64> = p.jacobians[name].iter().flatten().copied().collect();
            assert_close(
                &format!("posture {k} jacobian {name}"),
                &jacobian_rows(&jac),
                &want_j,
                tol,
            );
        }
        assert_close(
            &format!("posture {k} com"),
            &flat(kin.com().iter().copied()),
            &p.com,
            tol,
        );
        let jc = kin.com_jacobian();
        let rows: Vec<f64> = (0..3)
            .flat_map(|r| {
                (0..6)
                    .map(move |c| jc.base[(r, c)])
                    .chain((0..N).map(move |c| jc.joints[(r, c)]))
            })
            .map(f64_of)
            .collect();
        let want: Vec<f64> = p.com_jacobian.iter().flatten().copied().collect();
        assert_close(&format!("posture {k} com jacobian"), &rows, &want, tol);
        assert_close(
            &format!("posture {k} gravity"),
            &force_vec(&kin.gravity(&env)),
            &p.gravity,
            tol,
        );
        let hw = &p.hand_wrench;
        let s = side(&hw.side);
        let w = Wrench {
            force: vec3(&hw.force),
            moment: vec3(&hw.moment),
        };
        let grip = kin.hand(s).expect("hand");
        let link = model.hand(s).expect("hand").link;
        let tau = kin.static_torques(&env, &[(link, grip, w)]).expect("link");
        assert_close(
            &format!("posture {k} static torques"),
            &force_vec(&tau),
            &p.static_torques,
            tol,
        );
    }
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
    check(
        &subject::whole_body::<f64>().expect("model"),
        "pinocchio/whole_body.json",
        1e-9,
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
