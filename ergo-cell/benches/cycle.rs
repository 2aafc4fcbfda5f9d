//! The control cycle's cost per step, replayed: the closed loop of the
//! workstation program (the standard subject through the whole task, 47 s,
//! 23 500 FRI cycles) runs once in virtual time to record the cycle's
//! inputs; they are then replayed through a fresh [`Cell`] on one thread,
//! several times, each step timed by the host's clock. A step's cost is its
//! fastest replay (the machine's interruptions fall on single replays).
//!
//! `cargo bench -p ergo-cell --bench cycle` prints the distribution, the
//! worst steps and what they did; `-- f32` replays in single precision;
//! `-- icount K` replays with the cycle's step `K` alone inside
//! `cycle::measure`, for `valgrind --tool=callgrind
//! --toggle-collect='cycle::measure*'` (`benches/cycle.sh` runs both).

use std::hint::black_box;
use std::time::Instant as Clock;

use ergo_cell::{Cell, Inputs, Output};
use ergo_core::Real;
use ergo_examples::scenario::Scenario;
use ergo_examples::{virtual_time, world};
use nalgebra::SVector;

/// Replays per timing run.
const REPLAYS: usize = 7;
/// Worst steps listed.
const WORST: usize = 8;

/// The measured region: callgrind counts only inside this function.
#[inline(never)]
fn measure<T: Real>(cell: &mut Cell<T>, inputs: &Inputs<T>) -> Output<T> {
    black_box(cell.step(black_box(inputs), &mut ()))
}

/// The recorded run, its configuration and the robot's start.
struct Recording<T: Real> {
    config: ergo_cell::CellConfig<T>,
    q0: SVector<T, 7>,
    inputs: Vec<Inputs<T>>,
}

fn recording<T: Real>() -> Recording<T> {
    let s = Scenario::standard();
    let o = virtual_time::run(&s).expect("the closed loop runs");
    let config = s.config();
    let q0 = world::home_joints(&config).expect("home");
    // Through the record format: what a board would replay, in T.
    let inputs = o
        .log
        .inputs
        .iter()
        .map(|i| ergo_cell::record::decode(&ergo_cell::record::encode(i)).expect("record"))
        .collect();
    let subject = ergo_core::body::anthropometry::Anthropometry::de_leva(
        s.sex,
        real(s.mass),
        real(s.anthropometry.stature),
    )
    .expect("subject");
    let mut c = ergo_cell::CellConfig::kim2019(subject);
    c.tool_mass = real(config.tool_mass);
    c.timing.dead_zone = real(config.timing.dead_zone);
    c.timing.delay = real(config.timing.delay);
    Recording {
        config: c,
        q0: q0.map(real),
        inputs,
    }
}

fn real<T: Real>(x: f64) -> T {
    ergo_core::real(x)
}

/// One replay: each step's nanoseconds and output.
fn replay<T: Real>(r: &Recording<T>) -> Vec<(u64, Output<T>)> {
    let mut cell = Cell::new(&r.config, &r.q0).expect("cell");
    r.inputs
        .iter()
        .map(|i| {
            let started = Clock::now();
            let out = measure(&mut cell, i);
            (started.elapsed().as_nanos() as u64, out)
        })
        .collect()
}

fn percentile(sorted: &[u64], q: f64) -> f64 {
    let at = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[at] as f64 * 1e-3
}

fn timing<T: Real>(label: &str) {
    let r = recording::<T>();
    let runs: Vec<_> = (0..REPLAYS).map(|_| replay(&r)).collect();
    let outputs: Vec<Output<T>> = runs[0].iter().map(|(_, o)| *o).collect();
    let best: Vec<u64> = (0..r.inputs.len())
        .map(|k| runs.iter().map(|run| run[k].0).min().unwrap_or(0))
        .collect();
    let optimising = |k: usize| outputs[k].diagnostics.iterations > 0;
    println!(
        "{label}: {} steps, fastest of {REPLAYS} replays per step (µs; share of the 2 ms period)",
        best.len()
    );
    for (name, keep) in [
        ("all steps", None),
        ("without optimisation", Some(false)),
        ("with optimisation", Some(true)),
    ] {
        let mut v: Vec<u64> = (0..best.len())
            .filter(|&k| keep.is_none_or(|o| optimising(k) == o))
            .map(|k| best[k])
            .collect();
        v.sort_unstable();
        let worst = percentile(&v, 1.0);
        println!(
            "  {name:<22}{:>6}: median {:>7.2}, p99 {:>7.2}, p99.9 {:>7.2}, worst {worst:>7.2} ({:.2} %)",
            v.len(),
            percentile(&v, 0.5),
            percentile(&v, 0.99),
            percentile(&v, 0.999),
            worst / 20.0
        );
    }
    let mut order: Vec<usize> = (0..best.len()).collect();
    order.sort_by_key(|&k| std::cmp::Reverse(best[k]));
    println!(
        "  worst steps (index: µs, state, SQP iterations, evaluations, plan finished, transition):"
    );
    for &k in order.iter().take(WORST) {
        let o = &outputs[k];
        let d = &o.diagnostics;
        println!(
            "    {k:>6}: {:>7.2}  {:?}/{:?}, {} iterations, {} evaluations{}{}",
            best[k] as f64 * 1e-3,
            d.state.phase,
            d.state.step,
            d.iterations,
            d.evaluations,
            if o.plan.is_some() {
                ", plan finished"
            } else {
                ""
            },
            if o.transition.is_some() {
                ", transition"
            } else {
                ""
            },
        );
    }
    let raw = runs.iter().flatten().map(|(ns, _)| *ns).max().unwrap_or(0);
    println!(
        "  slowest single replay of any step: {:.2} µs",
        raw as f64 * 1e-3
    );
}

/// Replays up to step `k` and measures it alone.
fn icount<T: Real>(k: usize) {
    let r = recording::<T>();
    let mut cell = Cell::new(&r.config, &r.q0).expect("cell");
    for (i, inputs) in r.inputs.iter().enumerate() {
        if i == k {
            let out = measure(&mut cell, inputs);
            println!(
                "step {k}: {:?}, {} iterations",
                out.diagnostics.state, out.diagnostics.iterations
            );
            return;
        }
        black_box(cell.step(inputs, &mut ()));
    }
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    match args.as_slice() {
        ["icount", k] => icount::<f64>(k.parse().expect("a step index")),
        ["icount", "f32", k] => icount::<f32>(k.parse().expect("a step index")),
        ["f32"] => timing::<f32>("f32"),
        _ => timing::<f64>("f64"),
    }
}
