//! The closed-loop program, shortened: every state of kim2019 Fig. 4 is
//! reached over the real adapters and the simulated cell, the overloading
//! drops by at least 20 % for the default subject, no FRI command leaves the
//! safety limits, and injected faults (a stalled suit, an FRI quality drop)
//! end in the documented safe behaviour.
//!
//! Each run plays its script in real time (38 s); the runs take turns.

use std::sync::Mutex;

use ergo_core::robot::task::{Phase, Step};
use ergo_examples::cell::{Outcome, PERIOD_MS, Sample, run};
use ergo_examples::report::first_handover;
use ergo_examples::scenario::{Scenario, Window};
use ergo_fri::{CommandMode, Config, Version};

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn play(s: &Scenario) -> Outcome {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    run(s).expect("the cell runs")
}

fn reached(o: &Outcome, phase: Phase) -> bool {
    o.transitions.iter().any(|t| t.to.phase == phase)
}

/// Every reply the simulated controller accepted: torques within the
/// LBR's limits, positions within its joint ranges and no faster than its
/// joint speeds, and finite.
fn within_safety_limits(o: &Outcome) {
    let limits = Config::lbr_iiwa_14(Version::V2_7, CommandMode::JointPositionTorque);
    let step = f64::from(PERIOD_MS) * 1e-3;
    let mut previous: Option<[f64; 7]> = None;
    let mut torques = 0;
    for r in &o.lbr.replies {
        if let Some(t) = r.torque {
            torques += 1;
            for (j, (t, max)) in t.iter().zip(limits.max_torque).enumerate() {
                assert!(t.is_finite() && t.abs() <= max + 1e-9, "torque {j}: {t}");
            }
        }
        if let Some(q) = r.position {
            for j in 0..7 {
                assert!(
                    q[j] >= limits.q_min[j] - 1e-9 && q[j] <= limits.q_max[j] + 1e-9,
                    "joint {j}"
                );
                if let Some(p) = previous {
                    assert!(
                        (q[j] - p[j]).abs() <= limits.max_velocity[j] * step + 1e-9,
                        "joint {j} step"
                    );
                }
            }
            previous = Some(q);
        }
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
            "{phase:?} never reached: {:?}\nlinks: {:?}",
            o.transitions,
            o.links
        );
    }
    let last = o.transitions.last().expect("transitions");
    assert_eq!(
        last.to.phase,
        Phase::Homing,
        "ends at home: {:?}\nlinks: {:?}",
        o.transitions,
        o.links
    );
    assert!(!reached(&o, Phase::Stopped));
    let (before, after, capacity) = first_handover(&o).expect("settled at the optimum");
    let (b, a) = (before.abs().sum(), after.abs().sum());
    assert!(a <= 0.8 * b, "overloading {b:.2} -> {a:.2} N·m");
    assert!(capacity >= 0.8 - 1e-6);
    within_safety_limits(&o);
    assert_eq!(o.links.fri.hold_invalid, 0);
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
    let holding = |t: f64| {
        o.samples.iter().any(|x| {
            x.time >= t - 0.05
                && x.time <= t + 0.05
                && x.state.phase == Phase::CoManipulation
                && x.state.step == Step::Holding
        })
    };
    assert!(holding(12.5), "holding the part when the suit stalls");
    assert!(
        o.samples
            .iter()
            .filter(|x| x.time > 12.3 && x.time < 13.4)
            .all(|x| x.overloading.is_none()),
        "no overloading from stale data"
    );
    assert!(
        tcp_travel(&o.samples, 12.3, 13.4) < 0.01,
        "the part stays put while the suit is stalled"
    );
    assert!(
        o.transitions
            .iter()
            .any(|t| t.time > 13.5 && t.to.phase == Phase::HandChange),
        "the task resumes after the stall"
    );
    assert!(o.links.fri.hold_quality > 0, "the session held for quality");
    assert_eq!(
        o.transitions.last().map(|t| t.to.phase),
        Some(Phase::Stopped)
    );
    assert!(o.lbr.aborted_overlays >= 1);
    within_safety_limits(&o);
}
