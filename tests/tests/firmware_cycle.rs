//! The firmware smoke's cycle on the host, in f32 and without QEMU: the
//! committed recording (`examples/firmware-smoke/data/inputs.bin`) replays
//! through a fresh `Cell<f32>` to exactly the digest the board must compute
//! (`examples/firmware-smoke/src/expected.rs`), through the whole cycle;
//! and the recording is what the workstation's closed loop records today,
//! for the cell the firmware builds.

use ergo_cell::{Cell, record};
use ergo_core::decide::optimal_posture::Status;
use ergo_core::robot::task::{Phase, State, Step};
use ergo_examples::scenario::Scenario;
use ergo_examples::{virtual_time, world};

#[path = "../../examples/firmware-smoke/src/cycle.rs"]
#[allow(dead_code, reason = "shared with the firmware, which uses all of it")]
mod cycle;
#[path = "../../examples/firmware-smoke/src/expected.rs"]
mod expected;

use cycle::{HEADER_LEN, Recording};

/// The recorded input sequence the firmware includes.
const RECORDING: &[u8] = include_bytes!("../../examples/firmware-smoke/data/inputs.bin");

#[test]
fn the_recording_replays_to_the_boards_digest_through_the_whole_cycle() {
    let recording = Recording::parse(RECORDING).expect("a recording");
    let mut cell = cycle::cell(&recording).expect("the cell");
    let replay = cycle::replay(&mut cell, &recording, &mut ()).expect("replays");
    let d = replay.digest();
    // Observe, decide (an optimisation spread over cycles that ends in a
    // target, and the approach to it), act.
    let plan = d.plans.first().expect("an optimisation finished");
    assert!(plan.target && plan.status == Status::Converged && plan.steps > 1);
    let approaching = State {
        phase: Phase::CoManipulation,
        step: Step::Approaching,
    };
    assert!(
        d.changes
            .iter()
            .any(|c| c.to == approaching && c.step >= plan.step)
    );
    assert!(d.overloading.count > 0 && d.torques.count > d.steps / 2);
    assert_eq!(d, expected::DIGEST);
}

#[test]
fn the_recording_is_the_closed_loops_for_the_firmwares_cell() {
    let s = Scenario::firmware();
    let config = s.config();
    assert_eq!(cycle::config::<f64>().expect("the firmware's cell"), config);
    let q0 = world::home_joints(&config).expect("home");
    let run = virtual_time::run(&s).expect("the closed loop runs");
    let steps = (RECORDING.len() - HEADER_LEN) / record::RECORD_LEN;
    let inputs = run.log.inputs.get(..steps).expect("the run is long enough");
    let mut recorded: Vec<u8> = q0.iter().flat_map(|&q| (q as f32).to_le_bytes()).collect();
    recorded.extend(inputs.iter().flat_map(record::encode));
    assert!(recorded == RECORDING, "the recording is not the run's");
    // The f64 cell of the run went through the states the f32 replay does.
    let mut cell = Cell::new(&config, &q0).expect("the run's cell");
    let states: Vec<State> = inputs
        .iter()
        .filter_map(|i| cell.step(i, &mut ()).transition.map(|t| t.to))
        .collect();
    let replayed: Vec<State> = expected::DIGEST.changes.iter().map(|c| c.to).collect();
    assert_eq!(states, replayed);
}
