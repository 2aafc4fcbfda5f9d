//! Properties of the control cycle under random faults, from random points
//! of the task: every step answers finite torques or an explicit hold; no
//! step runs more optimisation than its stated budget; a non-finite
//! measurement, a link that is not commanding, a stale, missing, foreign or
//! wrong-side body state and a hand fault always end in the documented
//! hold or safe state (`ergo_cell` crate docs, `ergo_core::robot::task`).

use std::sync::OnceLock;

use ergo_cell::{Cell, Command, HoldReason, Link, Output};
use ergo_core::body::Side;
use ergo_core::robot::task::{Fault, Phase};
use ergo_core::{Error, Input};
use ergo_tests::cell_world::{BodyFault, World, config};
use proptest::prelude::*;

/// Checkpoints along the fault-free task, every 200 steps from the start
/// to the first optimised hand-over.
fn checkpoints() -> &'static [(Cell<f64>, World)] {
    static C: OnceLock<Vec<(Cell<f64>, World)>> = OnceLock::new();
    C.get_or_init(|| {
        let c = config();
        let mut world = World::new(&c);
        let mut cell = Cell::new(&c, &world.q).expect("cell");
        world.tool = Some(Side::Right);
        let mut out = Vec::new();
        for k in 0..5_000 {
            if k % 200 == 0 {
                out.push((cell.clone(), world.clone()));
            }
            let o = cell.step(&world.inputs(), &mut ());
            world.advance(&o);
        }
        out
    })
}

/// What goes wrong in one step.
#[derive(Clone, Copy, Debug)]
struct Perturbation {
    body: BodyFault,
    link: Link,
    hand_fault: bool,
    tool: Option<Side>,
    nan_joint: Option<usize>,
}

fn perturbation() -> impl Strategy<Value = Perturbation> {
    let body = prop_oneof![
        6 => Just(BodyFault::None),
        1 => Just(BodyFault::Missing),
        1 => Just(BodyFault::Stale),
        1 => Just(BodyFault::OtherCharacter),
        1 => Just(BodyFault::OnlySide(Side::Left)),
        1 => Just(BodyFault::OnlySide(Side::Right)),
    ];
    let link = prop_oneof![
        30 => Just(Link::Commanding),
        2 => Just(Link::Degraded),
        1 => Just(Link::Monitoring),
    ];
    let tool =
        prop_oneof![8 => Just(Some(Side::Right)), 1 => Just(Some(Side::Left)), 1 => Just(None)];
    let nan = prop_oneof![30 => Just(None), 1 => (0usize..7).prop_map(Some)];
    (body, link, prop::bool::weighted(0.05), tool, nan).prop_map(
        |(body, link, hand_fault, tool, nan_joint)| Perturbation {
            body,
            link,
            hand_fault,
            tool,
            nan_joint,
        },
    )
}

/// Runs of the same perturbation.
fn runs() -> impl Strategy<Value = Vec<(Perturbation, usize)>> {
    prop::collection::vec((perturbation(), 1usize..60), 1..30)
}

/// The most SQP evaluations one step may run: `k (N + B + 5)` for `k`
/// iterations, plus the beginning's one evaluation
/// (`Optimizer::resume`'s stated cost).
fn evaluation_bound() -> usize {
    let c = config();
    let per_iteration = ergo_cell::BODY_JOINTS + c.plan.optimiser.max_backtracks + 5;
    c.plan.iterations_per_step * per_iteration + 1
}

/// Whether the body state of the world is usable for the task's hand.
fn usable(body: BodyFault, hand: Side) -> bool {
    match body {
        BodyFault::None => true,
        BodyFault::OnlySide(s) => s == hand,
        _ => false,
    }
}

fn check(prev: &Output<f64>, out: &Output<f64>, p: &Perturbation, stopped: bool) {
    let d = &out.diagnostics;
    match out.command {
        Command::Torque(t) => assert!(t.iter().all(|x| x.is_finite()), "{t:?}"),
        Command::Hold(_) => {}
    }
    if let Some(j) = p.nan_joint {
        let want = HoldReason::Invalid(Error::NotFinite(Input::JointAngle(j)));
        assert_eq!(out.command, Command::Hold(want));
        return;
    }
    if stopped {
        assert_eq!(out.command, Command::Hold(HoldReason::Stopped));
        assert_eq!(d.state.phase, Phase::Stopped);
        return;
    }
    assert!(d.iterations <= config().plan.iterations_per_step);
    assert!(
        d.evaluations <= evaluation_bound(),
        "{} evaluations",
        d.evaluations
    );
    if d.fault.is_some() {
        assert_eq!(
            d.desired, prev.diagnostics.desired,
            "a hold freezes the part"
        );
        assert!(
            matches!(out.command, Command::Torque(_)),
            "the impedance holds it"
        );
    }
    // The task judges the body for the phase and hand it is in when the
    // step begins.
    let (with_worker, hand) = (prev.diagnostics.with_worker, prev.diagnostics.hand);
    if with_worker && p.link == Link::Commanding && !p.hand_fault && !usable(p.body, hand) {
        assert_eq!(
            d.fault,
            Some(Fault::StaleBody),
            "{:?} for the {hand:?} hand",
            p.body
        );
    }
    if d.overloading.is_some() {
        assert!(
            p.tool.is_some_and(|s| usable(p.body, s)),
            "ΔΓ only from usable data"
        );
    }
    if p.link == Link::Degraded && d.state.phase != Phase::Stopped {
        assert_eq!(d.fault, Some(Fault::DegradedLink));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn every_step_is_bounded_and_every_fault_ends_in_its_safe_state(
        start in 0usize..25,
        runs in runs(),
    ) {
        let (cell, world) = &checkpoints()[start.min(checkpoints().len() - 1)];
        let (mut cell, mut world) = (cell.clone(), world.clone());
        let mut prev = cell.step(&world.inputs(), &mut ());
        world.advance(&prev);
        let mut stopped = prev.diagnostics.state.phase == Phase::Stopped;
        for (p, n) in runs {
            world.body = p.body;
            world.link = p.link;
            world.hand_fault = p.hand_fault;
            world.tool = p.tool;
            for _ in 0..n {
                let healthy = world.q;
                if let Some(j) = p.nan_joint {
                    world.q[j] = f64::NAN;
                }
                let out = cell.step(&world.inputs(), &mut ());
                world.q = healthy;
                check(&prev, &out, &p, stopped);
                stopped |= p.nan_joint.is_none() && p.link == Link::Monitoring;
                world.advance(&out);
                prev = out;
            }
        }
    }
}
