//! The closed-loop program, shortened, in virtual time: every state of
//! kim2019 Fig. 4 is reached over the real adapters and the simulated cell,
//! the overloading drops by at least 20 % for the default subject, no FRI
//! command leaves the safety limits, and injected faults (a stalled suit,
//! an FRI quality drop) end in the documented safe behaviour. The runs are
//! deterministic: each is compared exactly with its snapshot (state
//! transitions with their times, the optimisations, the ΔΓ table, the
//! links' counters) in `tests/tests/snapshots/`.

use std::fmt::Write as _;

use ergo_cell::Cell;
use ergo_core::robot::task::{Phase, Step};
use ergo_examples::outcome::{Outcome, Sample};
use ergo_examples::report::{JOINTS, first_handover, name};
use ergo_examples::scenario::{Scenario, Window};
use ergo_examples::virtual_time;
use ergo_examples::world::{self, PERIOD_MS};
use ergo_fri::{CommandMode, Config, Version};

fn play(s: &Scenario) -> Outcome {
    virtual_time::run(s).expect("the cell runs")
}

fn reached(o: &Outcome, phase: Phase) -> bool {
    o.transitions().iter().any(|t| t.to.phase == phase)
}

/// Every reply the simulated controller accepted: torques within the
/// LBR's limits, positions within its joint ranges and no faster than its
/// joint speeds over the cycles between two replies, and finite.
fn within_safety_limits(o: &Outcome) {
    let limits = Config::lbr_iiwa_14(Version::V2_7, CommandMode::JointPositionTorque);
    let period = f64::from(PERIOD_MS) * 1e-3;
    let mut previous: Option<(u32, [f64; 7])> = None;
    let mut torques = 0;
    for r in &o.lbr.replies {
        if let Some(t) = r.torque {
            torques += 1;
            for (j, (t, max)) in t.iter().zip(limits.max_torque).enumerate() {
                assert!(t.is_finite() && t.abs() <= max + 1e-9, "torque {j}: {t}");
            }
        }
        let Some(q) = r.position else { continue };
        for (j, x) in q.iter().enumerate() {
            let (lo, hi) = (limits.q_min[j], limits.q_max[j]);
            assert!(*x >= lo - 1e-9 && *x <= hi + 1e-9, "joint {j}");
        }
        if let Some((seq, p)) = previous {
            let cycles = f64::from(r.reflected.wrapping_sub(seq));
            for (j, (x, y)) in q.iter().zip(p).enumerate() {
                let step = limits.max_velocity[j] * period * cycles;
                assert!((x - y).abs() <= step + 1e-9, "joint {j} step");
            }
        }
        previous = Some((r.reflected, q));
    }
    assert!(torques > 1000, "torque commands were sent");
}

fn tcp_travel(samples: &[Sample], from: f64, to: f64) -> f64 {
    let window: Vec<_> = samples
        .iter()
        .filter(|s| s.time >= from && s.time <= to)
        .collect();
    window
        .windows(2)
        .map(|w| (w[1].tcp - w[0].tcp).norm())
        .sum()
}

/// The run as text, for its snapshot: every number a run of the same code
/// reproduces exactly.
fn snapshot(o: &Outcome) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "transitions:");
    for t in o.transitions() {
        let _ = writeln!(s, "  {:>7.3} s  {} -> {}", t.time, name(t.from), name(t.to));
    }
    let _ = writeln!(s, "optimisations:");
    for p in &o.log.plans {
        let _ = writeln!(
            s,
            "  body at {:>7.3} s  {:?} hand: {:?}, {} iterations in {} cycles, objective {:.4} -> {:.4}, M̃ {:.4}, target {}",
            p.body_time.secs_f64(),
            p.hand,
            p.status,
            p.iterations,
            p.steps,
            p.before.objective,
            p.after.objective,
            p.after.capacity.unwrap_or(f64::NAN),
            p.target.map_or("none".into(), |t| {
                let v = t.pose.translation.vector;
                format!("({:.4}, {:.4}, {:.4})", v.x, v.y, v.z)
            }),
        );
    }
    if let Some((before, after, _)) = first_handover(o) {
        let _ = writeln!(s, "first hand-over |ΔΓ| (N·m), initial -> optimised:");
        for (j, n) in JOINTS.iter().enumerate() {
            let _ = writeln!(s, "  {n:<9}{:>8.3}{:>8.3}", before[j].abs(), after[j].abs());
        }
    }
    let l = &o.links;
    let f = &l.fri;
    let _ = writeln!(
        s,
        "FRI: {} received, {} replies, {} commands, {} clamped, holds {} missed / {} quality / {} application; controller: {} replies, {} aborted overlays",
        f.received,
        f.replies,
        f.commands,
        f.clamped,
        f.hold_missed,
        f.hold_quality,
        f.hold_app,
        o.lbr.replies.len(),
        l.fri_aborted
    );
    let m = &l.mvn;
    let _ = writeln!(
        s,
        "MVN: {} datagrams, {} body states, {} malformed, {} late or duplicate",
        m.datagrams, m.updates, m.malformed, m.late_or_duplicate
    );
    let c = &l.can;
    let _ = writeln!(
        s,
        "CAN: {} frames received, {} cycles without feedback, {} EMCY, {} hand re-initialisations",
        c.received, c.missed_feedback, c.emcy, l.hand_resets
    );
    s
}

#[test]
fn the_whole_cycle_reduces_the_overloading() {
    let s = Scenario::short();
    let o = play(&s);
    for phase in [
        Phase::PartPicking,
        Phase::CoManipulation,
        Phase::HandChange,
        Phase::Replanning,
        Phase::ReturningPart,
    ] {
        assert!(
            reached(&o, phase),
            "{phase:?} never reached: {:?}",
            o.transitions()
        );
    }
    let last = o.transitions().last().expect("transitions");
    assert_eq!(last.to.phase, Phase::Homing, "ends at home");
    assert!(!reached(&o, Phase::Stopped));
    let (before, after, capacity) = first_handover(&o).expect("settled at the optimum");
    let (b, a) = (before.abs().sum(), after.abs().sum());
    assert!(a <= 0.8 * b, "overloading {b:.2} -> {a:.2} N·m");
    assert!(capacity >= 0.8 - 1e-6);
    within_safety_limits(&o);
    assert_eq!(o.links.fri.hold_invalid, 0);
    // A new goal moves the null-space rest posture along the trajectory, so
    // the torques stay well inside the limits: nothing is clamped.
    assert_eq!(o.links.fri.clamped, 0, "{:?}", o.links.fri);
    insta::assert_snapshot!(snapshot(&o));
}

#[test]
fn faults_end_in_the_documented_safe_behaviour() {
    let mut s = Scenario::short();
    // While the worker holds the part at the first optimum: the suit stalls
    // for 1.5 s (the robot holds the part still), later the FRI replies are
    // lost (quality below GOOD: the session and the task hold), and last
    // they are lost for good (the controller aborts: the task stops).
    s.faults.suit_stall = Some(Window {
        from: 12.0,
        to: 13.5,
    });
    s.faults.fri_loss = Some((
        Window {
            from: 24.0,
            to: 34.0,
        },
        0.9,
    ));
    let o = play(&s);
    let samples = &o.log.samples;
    let holding = |t: f64| {
        samples.iter().any(|x| {
            x.time >= t - 0.05
                && x.time <= t + 0.05
                && x.state.phase == Phase::CoManipulation
                && x.state.step == Step::Holding
        })
    };
    assert!(holding(12.5), "holding the part when the suit stalls");
    assert!(
        samples
            .iter()
            .filter(|x| x.time > 12.2 && x.time < 13.4)
            .all(|x| x.overloading.is_none()),
        "no overloading from stale data"
    );
    assert!(
        tcp_travel(samples, 12.2, 13.4) < 0.01,
        "the part stays put while the suit is stalled"
    );
    assert!(
        o.transitions()
            .iter()
            .any(|t| t.time > 13.5 && t.to.phase == Phase::HandChange),
        "the task resumes after the stall"
    );
    assert!(o.links.fri.hold_quality > 0, "the session held for quality");
    assert_eq!(
        o.transitions().last().map(|t| t.to.phase),
        Some(Phase::Stopped)
    );
    assert!(o.lbr.aborted_overlays >= 1);
    within_safety_limits(&o);
    insta::assert_snapshot!(snapshot(&o));
}

#[test]
fn the_recorded_inputs_replay_to_the_same_decisions() {
    let s = Scenario::short();
    let o = play(&s);
    let config = s.config();
    let q0 = world::home_joints(&config).expect("home");
    let mut cell = Cell::new(&config, &q0).expect("cell");
    let (mut transitions, mut plans) = (Vec::new(), Vec::new());
    for i in &o.log.inputs {
        let out = cell.step(i, &mut ());
        transitions.extend(out.transition);
        plans.extend(out.plan);
    }
    assert_eq!(transitions, o.log.transitions);
    assert_eq!(plans, o.log.plans);
}
