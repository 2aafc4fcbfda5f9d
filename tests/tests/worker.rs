//! The simulated worker of `ergo_hal_sim::worker`: it reaches the part with
//! its feet planted, settles in the weighted minimum-displacement posture
//! that Pinocchio and SLSQP find (`tests/refgen/worker_ref.py`), ends up in
//! the displayed posture when the part is where that posture puts the hand
//! (as the MVN stream reports it), follows its script (tool, hand change,
//! walk, push), survives unreachable targets, refuses bad settings and
//! streams through the simulated suit.

use std::sync::{Arc, Mutex};

use ergo_core::body::Side;
use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_core::body::kinematics::{Kinematics, Posture};
use ergo_core::body::presets::{sagittal, whole_body};
use ergo_hal_sim::suit::{Character, Suit, SuitConfig};
use ergo_hal_sim::worker::{
    PUSH_DIRECTION, SharedWorker, Worker, WorkerConfig, WorkerEvent, rest_arm, script,
    whole_body_from_sagittal,
};
use ergo_mvn::mapping::Mapping;
use ergo_mvn::session::{Session, SessionConfig};
use nalgebra::{SVector, Vector2, Vector3};
use proptest::prelude::*;
use serde::Deserialize;

/// Step of the simulation (s): the program's 500 Hz.
const DT: f64 = 0.002;

fn anthropometry() -> Anthropometry<f64> {
    Anthropometry::de_leva(Sex::Male, 75.0, 1.80).expect("anthropometry")
}

fn position() -> Vector2<f64> {
    Vector2::new(0.4, -0.3)
}

fn config() -> WorkerConfig {
    WorkerConfig::default_for(anthropometry(), position())
}

/// Steps `w` from `from` to `to` (s), calling `each` after every step.
fn run(w: &mut Worker, from: f64, to: f64, mut each: impl FnMut(&Worker, f64)) {
    let steps = ((to - from) / DT).round() as usize;
    for k in 1..=steps {
        let t = from + k as f64 * DT;
        w.step(t, DT).expect("step");
        each(w, t);
    }
}

/// World heel and toe of both feet.
fn feet(w: &Worker, p: &Posture<f64, 23>) -> [Vector3<f64>; 4] {
    let kin = Kinematics::compute(w.model(), p).expect("kinematics");
    let (rh, rt) = kin.heel_toe(Side::Right).expect("right");
    let (lh, lt) = kin.heel_toe(Side::Left).expect("left");
    [rh, rt, lh, lt]
}

fn max_shift(a: &[Vector3<f64>; 4], b: &[Vector3<f64>; 4], by: &Vector3<f64>) -> f64 {
    a.iter()
        .zip(b)
        .map(|(a, b)| (b - a - by).norm())
        .fold(0.0, f64::max)
}

/// A target in front of the right shoulder at chest height.
fn reachable() -> Vector3<f64> {
    Vector3::new(position().x + 0.45, position().y - 0.2, 1.05)
}

#[test]
fn reaches_a_reachable_target_with_the_feet_planted() {
    let mut w = Worker::new(config()).expect("worker");
    let start = feet(&w, &w.posture());
    w.set_hand_target(Some(reachable()));
    let mut slid = 0.0_f64;
    run(&mut w, 0.0, 2.5, |w, _| {
        slid = slid.max(max_shift(&start, &feet(w, &w.posture()), &Vector3::zeros()));
    });
    let error = (w.grip() - reachable()).norm();
    assert!(error < 0.01, "grip {:.4} m from the target", error);
    assert!(slid < 1e-3, "feet moved {slid} m");
    // The grip is the operating hand's grip point.
    let kin = Kinematics::compute(w.model(), &w.posture()).expect("kinematics");
    assert!((kin.hand(Side::Right).expect("hand") - w.grip()).norm() < 1e-12);
    // Both heels and toes stay on the ground.
    for p in start {
        assert!(p.z.abs() < 1e-9, "{p}");
    }
}

#[test]
fn low_and_far_targets_move_legs_and_trunk() {
    let mut w = Worker::new(config()).expect("worker");
    let low = Vector3::new(position().x + 0.5, position().y - 0.2, 0.55);
    w.set_hand_target(Some(low));
    run(&mut w, 0.0, 3.0, |_, _| {});
    assert!((w.grip() - low).norm() < 0.01);
    let q = w.posture().q;
    let bend = q[whole_body::RIGHT_LEG] + q[whole_body::LUMBAR];
    assert!(bend > 0.5, "hip and trunk flexion {bend}");
    assert!((q[whole_body::RIGHT_LEG + 3] - q[whole_body::LEFT_LEG + 3]).abs() < 1e-12);
}

/// The grip's world position in the whole-body posture `q` with the feet
/// where the worker at `position()` stands.
fn grip_of(q: &SVector<f64, 23>, side: Side) -> Vector3<f64> {
    let model = whole_body::model(&anthropometry()).expect("model");
    let mut p = Posture::standing(&model, Side::Right, q).expect("standing");
    p.position += Vector3::new(position().x, position().y, 0.0);
    Kinematics::compute(&model, &p)
        .expect("kinematics")
        .hand(side)
        .expect("hand")
}

/// The sagittal posture of `worker` at time `t` as the MVN stream carries
/// it: the suit's datagrams decoded by ergo-mvn's session and mapped onto
/// the sagittal model (segment poses, type 02).
fn streamed_sagittal(worker: &SharedWorker, t: f64, side: Side) -> SVector<f64, 5> {
    let a = anthropometry();
    let mut suit = Suit::new(SuitConfig {
        rate_hz: 120.0,
        characters: vec![character(worker)],
        split_items: None,
        meta_every: 0,
        start_of_day_ms: 0,
    })
    .expect("suit");
    let model = sagittal::model(&a, side).expect("model");
    let mut rx = session(Mapping::sagittal(&model, side).expect("mapping"));
    for d in suit.sample(t).expect("sample") {
        let _ = rx.handle(&d, None, ergo_core::time::Instant::ZERO);
    }
    rx.latest().expect("a body state").posture.q
}

fn character(worker: &SharedWorker) -> Character {
    Character {
        id: 0,
        name: "worker".into(),
        anthropometry: anthropometry(),
        script: script(Arc::clone(worker)),
        props: 0,
        fingers: false,
    }
}

fn session<const N: usize>(mapping: Mapping<f64, N>) -> Session<f64, Mapping<f64, N>, Vec<u8>> {
    Session::new(SessionConfig::default(), mapping, vec![0; 4096])
}

fn degrees(q: &SVector<f64, 5>) -> [f64; 5] {
    q.map(f64::to_degrees).into()
}

#[test]
fn aligned_worker_ends_in_the_displayed_posture() {
    for side in [Side::Right, Side::Left] {
        // A displayed optimum: knees and hips bent, pelvis level, arm forward.
        let guide = SVector::<f64, 5>::from([0.5, 0.8, 0.3, 0.9, 1.1]);
        let target = grip_of(&whole_body_from_sagittal(&guide, side), side);
        let worker: SharedWorker = Arc::new(Mutex::new(
            Worker::new(WorkerConfig {
                operating_hand: side,
                ..config()
            })
            .expect("worker"),
        ));
        {
            let mut w = worker.lock().expect("lock");
            w.set_guide(Some(guide));
            w.set_hand_target(Some(target));
            run(&mut w, 0.0, 4.0, |_, _| {});
            assert!((w.grip() - target).norm() < 0.01);
        }
        let seen = streamed_sagittal(&worker, 4.0, side);
        let error = (seen - guide).amax().to_degrees();
        assert!(
            error < 0.1,
            "{side:?}: streamed {:?}° vs displayed {:?}°",
            degrees(&seen),
            degrees(&guide)
        );
    }
}

#[test]
fn unaligned_worker_keeps_its_own_posture() {
    let guide = SVector::<f64, 5>::from([0.5, 0.8, 0.3, 0.9, 1.1]);
    let target = grip_of(&whole_body_from_sagittal(&guide, Side::Right), Side::Right);
    let mut w = Worker::new(WorkerConfig {
        alignment: 0.0,
        ..config()
    })
    .expect("worker");
    w.set_guide(Some(guide));
    w.set_hand_target(Some(target));
    run(&mut w, 0.0, 4.0, |_, _| {});
    assert!((w.grip() - target).norm() < 0.01);
    // Reached with less knee bend than shown: the legs are the costly joints.
    assert!(w.posture().q[whole_body::RIGHT_LEG + 3] < guide[sagittal::KNEE] - 0.1);
}

/// `tests/data/worker/reference.json`, written by `tests/refgen/worker_ref.py`.
#[derive(Deserialize)]
struct Reference {
    coordinates: Vec<Vec<usize>>,
    weights: Vec<f64>,
    habitual: Vec<f64>,
    cases: Vec<Case>,
}

#[derive(Deserialize)]
struct Case {
    target: [f64; 3],
    u: Vec<f64>,
    objective: f64,
}

/// From rest, the worker settles where Pinocchio and SLSQP put the weighted
/// minimum-displacement posture: the grip at the target, the reference
/// objective reached (or beaten) and the same joint angles.
#[test]
fn settles_in_the_reference_minimum_displacement_posture() {
    let r: Reference = ergo_tests::oracle::load("worker/reference.json");
    let objective = |q: &SVector<f64, 23>| -> f64 {
        r.coordinates
            .iter()
            .zip(&r.weights)
            .map(|(c, w)| w * (q[c[0]] - r.habitual[c[0]]).powi(2))
            .sum()
    };
    assert!(r.cases.len() >= 8);
    for (k, case) in r.cases.iter().enumerate() {
        let mut w = Worker::new(WorkerConfig::default_for(anthropometry(), Vector2::zeros()))
            .expect("worker");
        let target = Vector3::from(case.target);
        w.set_hand_target(Some(target));
        run(&mut w, 0.0, 6.0, |_, _| {});
        let q = w.posture().q;
        assert!(
            (w.grip() - target).norm() < 2e-4,
            "case {k}: grip {}",
            w.grip()
        );
        let (got, want) = (objective(&q), case.objective);
        assert!(
            got <= want * 1.001 + 1e-6,
            "case {k}: objective {got} vs {want}"
        );
        for (c, u) in r.coordinates.iter().zip(&case.u) {
            for &j in c {
                assert!(
                    (q[j] - u).abs() < 0.02,
                    "case {k} joint {j}: {} vs {u}",
                    q[j]
                );
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The sagittal model's hand in its base frame is at the x, z of the
    /// whole-body hand, and the stream maps the whole-body posture back.
    #[test]
    fn whole_body_from_sagittal_inverts_the_projection(
        hip in -0.3..1.5_f64, knee in 0.0..2.0_f64, ankle in -0.5..0.5_f64,
        shoulder in -0.5..2.5_f64, elbow in 0.0..2.0_f64, left in any::<bool>(),
    ) {
        let side = if left { Side::Left } else { Side::Right };
        let q = SVector::<f64, 5>::from([hip, knee, ankle, shoulder, elbow]);
        let a = anthropometry();
        let sag = sagittal::model(&a, side).expect("sagittal");
        let whole = whole_body::model(&a).expect("whole");
        let wq = whole_body_from_sagittal(&q, side);
        let hs = Kinematics::compute(&sag, &Posture::new(Vector3::zeros(), q)).expect("k").hand(side).expect("h");
        let hw = Kinematics::compute(&whole, &Posture::new(Vector3::zeros(), wq)).expect("k").hand(side).expect("h");
        prop_assert!((hs.x - hw.x).abs() < 1e-9 && (hs.z - hw.z).abs() < 1e-9, "{hs} vs {hw}");
        let posture = Posture::standing(&whole, Side::Right, &wq).expect("standing");
        let still = Character {
            id: 0,
            name: "still".into(),
            anthropometry: a,
            script: Box::new(move |_| posture),
            props: 0,
            fingers: false,
        };
        let mut suit = Suit::new(SuitConfig {
            rate_hz: 60.0,
            characters: vec![still],
            split_items: None,
            meta_every: 0,
            start_of_day_ms: 0,
        }).expect("suit");
        let mut rx = session(Mapping::sagittal(&sag, side).expect("mapping"));
        for d in suit.sample(0.0).expect("sample") {
            let _ = rx.handle(&d, None, ergo_core::time::Instant::ZERO);
        }
        let back = rx.latest().expect("state").posture.q;
        prop_assert!((back - q).amax() < 1e-4, "{back} vs {q}");
    }

    /// Whatever the target, the body stays finite with its feet planted.
    #[test]
    fn any_target_leaves_a_finite_planted_body(
        x in -5.0..5.0_f64, y in -5.0..5.0_f64, z in -3.0..5.0_f64,
    ) {
        let mut w = Worker::new(config()).expect("worker");
        let start = feet(&w, &w.posture());
        w.set_hand_target(Some(Vector3::new(x, y, z)));
        run(&mut w, 0.0, 0.5, |_, _| {});
        let p = w.posture();
        prop_assert!(p.q.iter().chain(p.position.iter()).all(|v| v.is_finite()));
        prop_assert!(w.grip().iter().all(|v| v.is_finite()));
        prop_assert!(max_shift(&start, &feet(&w, &p), &Vector3::zeros()) < 1e-3);
    }
}

#[test]
fn unreachable_target_gets_as_close_as_it_can() {
    let mut w = Worker::new(config()).expect("worker");
    let far = Vector3::new(position().x + 3.0, position().y, 1.2);
    w.set_hand_target(Some(far));
    run(&mut w, 0.0, 4.0, |_, _| {});
    let g = w.grip();
    assert!(g.iter().all(|v| v.is_finite()));
    // Stretched toward it: the grip is well in front of the body.
    assert!(g.x > position().x + 0.5, "grip {g}");
    assert!((g - far).norm() < 3.0 - 0.5);
    // A non-finite target is no target.
    w.set_hand_target(Some(Vector3::new(f64::NAN, 0.0, 1.0)));
    w.step(4.0 + DT, DT).expect("step");
    assert!(w.grip().iter().all(|v| v.is_finite()));
}

#[test]
fn tool_and_hands_follow_the_script() {
    let mut w = Worker::new(WorkerConfig {
        events: vec![
            WorkerEvent::SwitchHands { t: 2.0 },
            WorkerEvent::PickTool { t: 0.2 },
        ],
        tool_mass: 4.0,
        ..config()
    })
    .expect("worker");
    let target = Vector3::new(position().x + 0.45, position().y, 1.0);
    w.set_hand_target(Some(target));
    assert_eq!(w.tool(), None);
    run(&mut w, 0.0, 1.9, |_, _| {});
    assert_eq!(w.tool(), Some((4.0, Side::Right)));
    assert!((w.grip() - target).norm() < 0.01);
    run(&mut w, 1.9, 5.0, |_, _| {});
    assert_eq!(w.tool(), Some((4.0, Side::Left)));
    assert_eq!(w.operating_hand(), Side::Left);
    let kin = Kinematics::compute(w.model(), &w.posture()).expect("kinematics");
    assert!((kin.hand(Side::Left).expect("left") - target).norm() < 0.01);
    assert!((w.grip() - kin.hand(Side::Left).expect("left")).norm() < 1e-12);
    // The freed right arm is back at rest.
    let mut rest = w.posture().q;
    rest_arm(&mut rest, Side::Right);
    let arm = whole_body::RIGHT_ARM..whole_body::RIGHT_ARM + 4;
    let q = w.posture().q;
    for j in arm {
        assert!(
            (q[j] - rest[j]).abs() < 0.01,
            "joint {j}: {} vs {}",
            q[j],
            rest[j]
        );
    }
}

#[test]
fn steps_to_a_new_spot_smoothly() {
    let to = position() + Vector2::new(0.3, 0.2);
    let mut w = Worker::new(WorkerConfig {
        events: vec![WorkerEvent::StepTo {
            t: 0.5,
            position: to,
            duration: 1.0,
        }],
        ..config()
    })
    .expect("worker");
    let target = Vector3::new(to.x + 0.45, to.y - 0.2, 1.0);
    w.set_hand_target(Some(target));
    let start = feet(&w, &w.posture());
    let mut along = Vec::new();
    run(&mut w, 0.0, 4.0, |w, t| {
        let f = feet(w, &w.posture());
        along.push((t, f[0] - start[0]));
        // All four contact points move together.
        let d = f[0] - start[0];
        assert!(max_shift(&start, &f, &d) < 1e-3, "t = {t}");
    });
    let moved = Vector3::new(0.3, 0.2, 0.0);
    assert!(max_shift(&start, &feet(&w, &w.posture()), &moved) < 1e-3);
    // Still before 0.5 s, monotone along the way, arrived by 1.5 s.
    for (t, d) in &along {
        if *t < 0.5 {
            assert!(d.norm() < 1e-9);
        }
        if *t >= 1.5 {
            assert!((d - moved).norm() < 1e-9);
        }
    }
    assert!(along.windows(2).all(|p| p[1].1.x >= p[0].1.x - 1e-12));
    assert!((w.grip() - target).norm() < 0.01);
}

#[test]
fn pushes_as_scripted() {
    let mut w = Worker::new(WorkerConfig {
        events: vec![WorkerEvent::Push {
            t: 1.0,
            force: 50.0,
            duration: 0.5,
        }],
        ..config()
    })
    .expect("worker");
    run(&mut w, 0.0, 0.9, |w, t| assert_eq!(w.push_force(t), None));
    run(&mut w, 0.9, 2.0, |w, t| {
        let expected = (1.0..1.5).contains(&t).then_some(PUSH_DIRECTION * 50.0);
        assert_eq!(w.push_force(t), expected, "t = {t}");
    });
    assert_eq!(PUSH_DIRECTION, -Vector3::y());
}

#[test]
fn history_interpolates_and_clamps() {
    let mut w = Worker::new(config()).expect("worker");
    w.set_hand_target(Some(reachable()));
    run(&mut w, 0.0, 1.0, |_, _| {});
    let (a, b) = (w.posture_at(1.0 - DT), w.posture_at(1.0));
    let mid = w.posture_at(1.0 - DT / 2.0);
    assert!((mid.q - (a.q + b.q) / 2.0).amax() < 1e-12);
    assert!((mid.position - (a.position + b.position) / 2.0).amax() < 1e-12);
    assert_eq!(w.posture_at(5.0).q, w.posture().q);
    let oldest = w.posture_at(0.0);
    assert_eq!(w.posture_at(-3.0).q, oldest.q);
    assert_eq!(b.q, w.posture().q);
}

#[test]
fn bad_settings_are_refused() {
    let bad = [
        WorkerConfig {
            tool_mass: f64::NAN,
            ..config()
        },
        WorkerConfig {
            tool_mass: 0.0,
            ..config()
        },
        WorkerConfig {
            reaction_time: 0.0,
            ..config()
        },
        WorkerConfig {
            reaction_time: -0.4,
            ..config()
        },
        WorkerConfig {
            alignment: 1.5,
            ..config()
        },
        WorkerConfig {
            position: Vector2::new(f64::INFINITY, 0.0),
            ..config()
        },
        WorkerConfig {
            events: vec![WorkerEvent::PickTool { t: f64::NAN }],
            ..config()
        },
        WorkerConfig {
            events: vec![WorkerEvent::StepTo {
                t: 1.0,
                position: position(),
                duration: 0.0,
            }],
            ..config()
        },
        WorkerConfig {
            events: vec![WorkerEvent::Push {
                t: 1.0,
                force: -5.0,
                duration: 1.0,
            }],
            ..config()
        },
    ];
    for c in bad {
        let shown = format!("{c:?}");
        let e = Worker::new(c).expect_err(&shown);
        assert!(!e.to_string().is_empty());
    }
    let mut a = anthropometry();
    a.stature = f64::NAN;
    assert!(Worker::new(WorkerConfig::default_for(a, position())).is_err());
    let mut w = Worker::new(config()).expect("worker");
    assert!(w.step(f64::NAN, DT).is_err());
    assert!(w.step(1.0, -DT).is_err());
    w.step(1.0, DT).expect("step");
    assert!(w.step(0.5, DT).is_err(), "time went back");
}

#[test]
fn a_poisoned_worker_keeps_streaming_its_last_posture() {
    let worker: SharedWorker = Arc::new(Mutex::new(Worker::new(config()).expect("worker")));
    let s = script(Arc::clone(&worker));
    assert_eq!(s(0.0).q, worker.lock().expect("lock").posture().q);
    {
        let mut w = worker.lock().expect("lock");
        w.set_hand_target(Some(reachable()));
        run(&mut w, 0.0, 0.5, |_, _| {});
    }
    let before = s(0.5);
    let poisoner = Arc::clone(&worker);
    let _ = std::thread::spawn(move || {
        let _guard = poisoner.lock();
        panic!("poison the worker");
    })
    .join();
    assert!(worker.is_poisoned());
    assert_eq!(s(0.1).q, before.q);
    assert_eq!(s(1.0).q, before.q);
    // A script made from a poisoned worker starts from its posture.
    let late = script(Arc::clone(&worker));
    assert!(late(2.0).q.iter().all(|x| x.is_finite()));
}

#[test]
fn the_stream_follows_the_worker() {
    // One virtual clock: the worker stepped at 500 Hz, the suit sampled at
    // 120 Hz, its datagrams decoded by ergo-mvn's receiver as they come.
    let worker: SharedWorker = Arc::new(Mutex::new(Worker::new(config()).expect("worker")));
    let model = sagittal::model(&anthropometry(), Side::Right).expect("model");
    let mut rx = session(Mapping::sagittal(&model, Side::Right).expect("mapping"));
    let mut suit = Suit::new(SuitConfig {
        rate_hz: 120.0,
        characters: vec![character(&worker)],
        split_items: None,
        meta_every: 0,
        start_of_day_ms: 0,
    })
    .expect("suit");
    let low = Vector3::new(position().x + 0.5, position().y - 0.2, 0.6);
    worker.lock().expect("lock").set_hand_target(Some(low));
    // Until the worker has settled and the stream shows what it does.
    let mut last = 0.0;
    let mut agreed = false;
    let mut seen = String::new();
    for k in 1..=600 {
        let t = f64::from(k) / 120.0;
        {
            let mut w = worker.lock().expect("lock");
            while last + DT <= t {
                last += DT;
                w.step(last, DT).expect("step");
            }
        }
        for d in suit.sample(t).expect("sample") {
            let now = ergo_core::time::Instant::from_micros((t * 1e6).round() as u64);
            let _ = rx.handle(&d, None, now);
        }
        let w = worker.lock().expect("lock");
        if let Some(state) = rx.latest()
            && t > 3.0
            && (w.grip() - low).norm() < 0.01
        {
            let q = w.posture().q;
            let knee = state.posture.q[sagittal::KNEE];
            let hip = state.posture.q[sagittal::HIP];
            seen = format!(
                "stream hip {hip:.3} knee {knee:.3}, worker hip {:.3} knee {:.3}",
                q[whole_body::RIGHT_LEG],
                q[whole_body::RIGHT_LEG + 3]
            );
            if (knee - q[whole_body::RIGHT_LEG + 3]).abs() < 0.02
                && (hip - q[whole_body::RIGHT_LEG]).abs() < 0.02
                && hip > 0.2
            {
                agreed = true;
                break;
            }
        }
    }
    assert!(
        agreed,
        "the streamed sagittal posture never matched the worker in 5 s: {seen}"
    );
}
