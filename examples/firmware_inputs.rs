//! Writes the firmware smoke's recorded input sequence and the digest the
//! board must reproduce: the first [`STEPS`] FRI cycles of the workstation's
//! [`Scenario::firmware`] run in virtual time (from the run's first cycle:
//! homing, the part picked, the tool observed, the first posture
//! optimisation spread over cycles, its target and the approach started)
//! go to `examples/firmware-smoke/data/inputs.bin`; their replay through a
//! fresh `Cell<f32>` on this machine gives the digest written to
//! `examples/firmware-smoke/src/expected.rs`.
//!
//! Before writing, it checks that the firmware's cell is the run's
//! (`cycle::config::<f64>()` equals the scenario's) and that the `f32`
//! replay goes through the same state changes as the `f64` cell of the
//! run did.

use std::error::Error;
use std::fmt::Write as _;
use std::path::Path;

use ergo_cell::{Cell, Inputs, record};
use ergo_core::robot::task::State;
use ergo_examples::scenario::Scenario;
use ergo_examples::{virtual_time, world};

#[path = "firmware-smoke/src/cycle.rs"]
#[allow(dead_code, reason = "shared with the firmware, which uses all of it")]
mod cycle;

use cycle::{Digest, Recording, Tally};

/// Cycles recorded: 8.5 s at 5 ms (the run is 8.6 s long); the first
/// optimisation ends, and the approach to its target starts, at about
/// 8.15 s.
const STEPS: usize = 1700;

fn main() -> Result<(), Box<dyn Error>> {
    let s = Scenario::firmware();
    let config = s.config();
    if config != cycle::config::<f64>()? {
        return Err("the scenario's cell is not the firmware's `cycle::config`".into());
    }
    let q0 = world::home_joints(&config)?;
    let run = virtual_time::run(&s)?;
    let inputs = run
        .log
        .inputs
        .get(..STEPS)
        .ok_or("the run is shorter than the recording")?;
    let mut bytes: Vec<u8> = q0.iter().flat_map(|&q| (q as f32).to_le_bytes()).collect();
    bytes.extend(inputs.iter().flat_map(record::encode));
    let recording = Recording::parse(&bytes)?;
    let replay = cycle::replay(&mut cycle::cell(&recording)?, &recording, &mut ())?;
    let digest = replay.digest();

    let recorded = changes(Cell::new(&config, &q0)?, inputs);
    println!("state changes, step: recording run (f64) | replay (f32)");
    for (r, c) in recorded.iter().zip(digest.changes) {
        println!(
            "  {:>5} | {:>5}  {:?}/{:?}",
            r.0, c.step, c.to.phase, c.to.step
        );
    }
    let states: Vec<State> = digest.changes.iter().map(|c| c.to).collect();
    if recorded.iter().map(|r| r.1).ne(states) {
        return Err("the f32 replay's state changes are not the recording run's".into());
    }
    for p in digest.plans {
        println!(
            "plan at step {}: {:?} hand, {:?}, {} iterations in {} steps, objective {}",
            p.step,
            p.hand,
            p.status,
            p.iterations,
            p.steps,
            f32::from_bits(p.objective)
        );
    }

    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("firmware-smoke");
    std::fs::create_dir_all(dir.join("data"))?;
    std::fs::write(dir.join("data/inputs.bin"), &bytes)?;
    std::fs::write(dir.join("src/expected.rs"), source(&digest))?;
    println!(
        "{STEPS} cycles ({} bytes) and their digest written under {}",
        bytes.len(),
        dir.display()
    );
    Ok(())
}

/// The state changes of `cell` over `inputs`: step and new state.
fn changes(mut cell: Cell<f64>, inputs: &[Inputs<f64>]) -> Vec<(usize, State)> {
    (0..)
        .zip(inputs)
        .filter_map(|(k, i)| cell.step(i, &mut ()).transition.map(|t| (k, t.to)))
        .collect()
}

/// `expected.rs`: the digest as a constant, laid out as rustfmt does.
fn source(d: &Digest<'_>) -> String {
    let mut s = String::from(
        "//! The digest of the `f32` replay of `data/inputs.bin` on the host,
//! written by `cargo run --release -p ergo-examples --bin firmware-inputs`:
//! the board (`cargo run --release` here) and the host test
//! `tests/tests/firmware_cycle.rs` must compute exactly this.

use crate::cycle::{Change, Digest, Finished, Tally};
use ergo_core::body::Side;
use ergo_core::decide::optimal_posture::Status;
use ergo_core::robot::task::{Phase, State, Step};

/// The host's digest.
pub(crate) const DIGEST: Digest<'static> = Digest {
",
    );
    let _ = writeln!(s, "    steps: {},", d.steps);
    let changes = d.changes.iter().map(|c| {
        format!(
            "Change {{
    step: {},
    to: State {{
        phase: Phase::{:?},
        step: Step::{:?},
    }},
}}",
            c.step, c.to.phase, c.to.step
        )
    });
    field(&mut s, "changes", &list(changes));
    let plans = d.plans.iter().map(|p| {
        format!(
            "Finished {{
    step: {},
    hand: Side::{:?},
    status: Status::{:?},
    target: {},
    iterations: {},
    steps: {},
    objective: 0x{:08x},
}}",
            p.step, p.hand, p.status, p.target, p.iterations, p.steps, p.objective
        )
    });
    field(&mut s, "plans", &list(plans));
    field(&mut s, "torques", &tally(&d.torques));
    let _ = writeln!(s, "    holds: {},", d.holds);
    field(&mut s, "overloading", &tally(&d.overloading));
    s.push_str("};\n");
    s
}

/// `name: value,` in the digest, `value`'s lines after the first indented.
fn field(s: &mut String, name: &str, value: &str) {
    let _ = writeln!(s, "    {name}: {},", value.replace('\n', "\n    "));
}

/// A slice of the expressions `items` (multi-line): one alone hugs the
/// brackets, several take a line each.
fn list(items: impl ExactSizeIterator<Item = String>) -> String {
    match items.len() {
        0 => "&[]".into(),
        1 => items.map(|i| format!("&[{i}]")).collect(),
        _ => {
            let body: String = items
                .map(|i| format!("    {},\n", i.replace('\n', "\n    ")))
                .collect();
            format!("&[\n{body}]")
        }
    }
}

fn tally(t: &Tally) -> String {
    format!(
        "Tally {{
    count: {},
    hash: 0x{:016x},
}}",
        t.count, t.hash
    )
}
