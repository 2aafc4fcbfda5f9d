//! The control cycle as library code, in a scripted world (no simulator):
//! the task's fault-free path with the posture optimisation spread over
//! steps, and the documented reaction to every fault.

use ergo_cell::{BodyStatus, Cell, Command, HoldReason, Link, Output};
use ergo_core::body::Side;
use ergo_core::robot::task::{Fault, Phase, State, Step};
use ergo_core::{Error, Input};
use ergo_tests::cell_world::{BodyFault, World, config};

fn st(phase: Phase, step: Step) -> State {
    State { phase, step }
}

/// Steps until `until` holds for an output (at most `limit` steps); every
/// output on the way is handed to `check`.
fn run(
    cell: &mut Cell<f64>,
    world: &mut World,
    limit: usize,
    mut check: impl FnMut(&Output<f64>),
    until: impl Fn(&Output<f64>) -> bool,
) -> Output<f64> {
    for _ in 0..limit {
        let out = cell.step(&world.inputs(), &mut ());
        check(&out);
        world.advance(&out);
        if until(&out) {
            return out;
        }
    }
    panic!("not reached in {limit} steps: {:?}", cell.state());
}

fn holding(o: &Output<f64>) -> bool {
    o.diagnostics.state == st(Phase::CoManipulation, Step::Holding)
}

/// A cell and its world at the first optimised hand-over (right hand).
fn at_the_optimum() -> (Cell<f64>, World, Vec<Output<f64>>) {
    let c = config();
    let mut world = World::new(&c);
    let mut cell = Cell::new(&c, &world.q).expect("cell");
    world.tool = Some(Side::Right);
    let mut outs = Vec::new();
    run(&mut cell, &mut world, 20_000, |o| outs.push(*o), holding);
    (cell, world, outs)
}

#[test]
fn the_fault_free_task_reaches_the_optimum_with_the_optimisation_spread() {
    let (_, _, outs) = at_the_optimum();
    let states: Vec<State> = outs
        .iter()
        .filter_map(|o| o.transition)
        .map(|t| t.to)
        .collect();
    assert_eq!(
        states,
        [
            st(Phase::Homing, Step::Waiting),
            st(Phase::PartPicking, Step::Moving),
            st(Phase::PartPicking, Step::Grasping),
            st(Phase::CoManipulation, Step::Moving),
            st(Phase::CoManipulation, Step::Waiting),
            st(Phase::CoManipulation, Step::Approaching),
            st(Phase::CoManipulation, Step::Holding),
        ]
    );
    let budget = config().plan.iterations_per_step;
    assert!(outs.iter().all(|o| o.diagnostics.iterations <= budget));
    assert!(
        outs.iter()
            .all(|o| matches!(o.command, Command::Torque(t) if t.iter().all(|x| x.is_finite())))
    );
    let plans: Vec<_> = outs.iter().filter_map(|o| o.plan).collect();
    assert_eq!(plans.len(), 1, "one optimisation");
    let p = plans[0];
    assert!(p.feasible && p.target.is_some(), "{p:?}");
    assert!(p.steps > 1, "spread over {} steps", p.steps);
    assert!(p.iterations <= p.steps * budget);
    assert!(p.after.objective < p.before.objective);
    assert!(p.after.capacity.is_some_and(|m| m >= 0.8 - 1e-6));
    let last = outs.last().expect("outputs");
    assert_eq!(last.diagnostics.target, p.target);
    assert_eq!(last.diagnostics.guide, Some((Side::Right, p.q)));
}

#[test]
fn a_stale_missing_foreign_or_wrong_side_body_state_holds_the_part() {
    for fault in [
        BodyFault::Stale,
        BodyFault::Missing,
        BodyFault::OtherCharacter,
        BodyFault::OnlySide(Side::Left),
    ] {
        let (mut cell, mut world, outs) = at_the_optimum();
        let desired = outs.last().expect("outputs").diagnostics.desired;
        world.body = fault;
        for _ in 0..200 {
            let out = cell.step(&world.inputs(), &mut ());
            world.advance(&out);
            assert_eq!(out.diagnostics.fault, Some(Fault::StaleBody), "{fault:?}");
            assert!(
                matches!(out.command, Command::Torque(_)),
                "the impedance keeps the part"
            );
            assert_eq!(out.diagnostics.desired, desired, "the part stays put");
            assert!(
                out.diagnostics.overloading.is_none(),
                "no ΔΓ from unusable data"
            );
            let want = match fault {
                BodyFault::Stale => BodyStatus::Stale,
                BodyFault::Missing => BodyStatus::Missing,
                BodyFault::OtherCharacter => BodyStatus::OtherCharacter,
                _ => BodyStatus::SideMissing(Side::Right),
            };
            assert_eq!(out.diagnostics.body, want);
        }
        world.body = BodyFault::None;
        let out = cell.step(&world.inputs(), &mut ());
        assert_eq!(out.diagnostics.fault, None, "resumes with fresh data");
    }
}

#[test]
fn a_wrong_side_state_starts_no_optimisation() {
    let c = config();
    let mut world = World::new(&c);
    let mut cell = Cell::new(&c, &world.q).expect("cell");
    world.tool = Some(Side::Right);
    // The step that enters the wait has planned before the task moved on:
    // from the next step on, only the left side's posture arrives.
    let waiting = |o: &Output<f64>| o.diagnostics.state == st(Phase::CoManipulation, Step::Waiting);
    let out = run(&mut cell, &mut world, 20_000, |_| {}, waiting);
    assert!(!out.diagnostics.optimising);
    world.body = BodyFault::OnlySide(Side::Left);
    for _ in 0..500 {
        let out = cell.step(&world.inputs(), &mut ());
        world.advance(&out);
        assert!(!out.diagnostics.optimising && out.plan.is_none());
        assert_eq!(out.diagnostics.fault, Some(Fault::StaleBody));
    }
}

#[test]
fn a_lost_link_stops_the_task_until_reset() {
    let (mut cell, mut world, _) = at_the_optimum();
    world.link = Link::Monitoring;
    for link in [Link::Monitoring, Link::Commanding, Link::Degraded] {
        world.link = link;
        let out = cell.step(&world.inputs(), &mut ());
        world.advance(&out);
        assert_eq!(out.command, Command::Hold(HoldReason::Stopped));
        assert_eq!(out.diagnostics.state.phase, Phase::Stopped);
    }
    cell.reset();
    world.link = Link::Monitoring;
    let out = cell.step(&world.inputs(), &mut ());
    assert_eq!(out.command, Command::Hold(HoldReason::NotCommanding));
    world.link = Link::Commanding;
    let out = cell.step(&world.inputs(), &mut ());
    assert!(matches!(out.command, Command::Torque(_)));
    assert_eq!(out.diagnostics.state.phase, Phase::Homing);
}

#[test]
fn nothing_is_commanded_before_the_link_commands() {
    let c = config();
    let mut world = World::new(&c);
    let mut cell = Cell::new(&c, &world.q).expect("cell");
    world.link = Link::Monitoring;
    for _ in 0..100 {
        let out = cell.step(&world.inputs(), &mut ());
        world.advance(&out);
        assert_eq!(out.command, Command::Hold(HoldReason::NotCommanding));
        assert_eq!(out.transition, None);
    }
}

#[test]
fn a_degraded_link_or_a_hand_fault_with_the_part_holds() {
    for (link, hand_fault, fault) in [
        (Link::Degraded, false, Fault::DegradedLink),
        (Link::Commanding, true, Fault::Hand),
    ] {
        let (mut cell, mut world, outs) = at_the_optimum();
        let desired = outs.last().expect("outputs").diagnostics.desired;
        world.link = link;
        world.hand_fault = hand_fault;
        for _ in 0..100 {
            let out = cell.step(&world.inputs(), &mut ());
            world.advance(&out);
            assert_eq!(out.diagnostics.fault, Some(fault));
            assert_eq!(out.diagnostics.desired, desired);
            assert!(matches!(out.command, Command::Torque(_)));
        }
    }
}

#[test]
fn a_non_finite_measurement_is_named_and_held() {
    let (mut cell, mut world, _) = at_the_optimum();
    world.q[3] = f64::NAN;
    let out = cell.step(&world.inputs(), &mut ());
    assert_eq!(
        out.command,
        Command::Hold(HoldReason::Invalid(Error::NotFinite(Input::JointAngle(3))))
    );
    world.q[3] = 0.0;
    world.tau_ext[6] = f64::INFINITY;
    let out = cell.step(&world.inputs(), &mut ());
    assert_eq!(
        out.command,
        Command::Hold(HoldReason::Invalid(Error::NotFinite(Input::Torque(6))))
    );
}

#[test]
fn the_meter_is_read_at_the_stage_boundaries() {
    let (mut cell, world, _) = at_the_optimum();
    let mut ticks = 0;
    let mut meter = || {
        ticks += 100;
        ticks
    };
    let out = cell.step(&world.inputs(), &mut meter);
    let c = out.diagnostics.costs;
    assert_eq!((c.observe, c.decide, c.act), (100, 100, 100));
}
