//! What a run produced: the station's log, the links' counters, and what
//! is computed from them (ΔΓ once the worker settled, the replayed cost).

use ergo_cell::{Cell, CellConfig, Inputs, Plan};
use ergo_core::robot::task::{Phase, State, Step, Transition};
use ergo_hal_sim::lbr::Report;
use ergo_mvn::session::SessionStats;
use nalgebra::{Isometry3, SVector, Vector3};

/// Sagittal joints.
pub const J: usize = ergo_cell::BODY_JOINTS;

/// One logged instant, for the figure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Time (s).
    pub time: f64,
    /// Task state.
    pub state: State,
    /// ΔΓ per sagittal joint (N·m), if the body was fresh.
    pub overloading: Option<SVector<f64, J>>,
    /// The worker's pelvis (world, m).
    pub pelvis: Vector3<f64>,
    /// The robot's TCP (world, m).
    pub tcp: Vector3<f64>,
}

/// The cost of one cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cost {
    /// Time of the cell's step (s, the host's clock).
    pub seconds: f64,
    /// Whether the step ran posture optimisation iterations.
    pub optimised: bool,
}

/// What the station logged.
#[derive(Clone, Debug, Default)]
pub struct Log {
    /// State changes.
    pub transitions: Vec<Transition<f64>>,
    /// Every finished optimisation, feasible or not.
    pub plans: Vec<Plan<f64>>,
    /// Every tenth cycle, for the figure.
    pub samples: Vec<Sample>,
    /// The cell's inputs of every cycle, in order (a recording).
    pub inputs: Vec<Inputs<f64>>,
    /// The cost of every cycle.
    pub costs: Vec<Cost>,
    /// Times the hand was re-initialised after a fault.
    pub hand_resets: u32,
}

/// The link statistics of a run.
#[derive(Clone, Copy, Debug)]
pub struct Links {
    /// FRI client counters.
    pub fri: ergo_fri::Counters,
    /// FRI replies the controller logged, and their median and largest round trip (µs).
    pub fri_round_trip_us: (usize, u64, u64),
    /// Overlays the controller aborted (quality POOR).
    pub fri_aborted: u64,
    /// MVN session counters.
    pub mvn: SessionStats,
    /// SoftHand master counters.
    pub can: ergo_softhand::Counters,
    /// Times the hand was re-initialised after a fault.
    pub hand_resets: u32,
}

/// What a run produced.
#[derive(Debug)]
pub struct Outcome {
    /// The station's log.
    pub log: Log,
    /// ΔΓ measured once the worker settled at each optimised target: (plan index, ΔΓ).
    pub settled: Vec<(usize, SVector<f64, J>)>,
    /// Cell cost per cycle when the run's inputs are replayed through a
    /// fresh cell on its own (same decisions, nothing else running).
    pub replayed: Vec<Cost>,
    /// Link statistics.
    pub links: Links,
    /// The simulated controller's log.
    pub lbr: Report,
    /// The robot base in the world.
    pub robot_base: Isometry3<f64>,
}

impl Outcome {
    /// The outcome of a run whose station logged `log`, with the links'
    /// counters and the simulated controller's report; replays the inputs
    /// through a fresh cell of `config` at `q0`.
    pub fn new(
        log: Log,
        links: Links,
        lbr: Report,
        config: &CellConfig<f64>,
        q0: &SVector<f64, 7>,
    ) -> Result<Self, ergo_core::Error> {
        Ok(Self {
            settled: settled(&log.samples, &log.plans),
            replayed: replay(config, q0, &log.inputs)?,
            log,
            links,
            lbr,
            robot_base: config.geometry.robot_base,
        })
    }

    /// State changes.
    pub fn transitions(&self) -> &[Transition<f64>] {
        &self.log.transitions
    }

    /// The optimisations that found no feasible posture.
    pub fn failed_optimisations(&self) -> usize {
        self.log.plans.iter().filter(|p| p.target.is_none()).count()
    }
}

/// The FRI round trips the simulated controller logged: count, median and
/// largest (µs).
pub fn round_trips(report: &Report) -> (usize, u64, u64) {
    let mut l = report.latencies_us();
    l.sort_unstable();
    (
        l.len(),
        l.get(l.len() / 2).copied().unwrap_or(0),
        l.last().copied().unwrap_or(0),
    )
}

/// The recorded inputs through a fresh cell, for its cost alone.
pub fn replay(
    config: &CellConfig<f64>,
    q0: &SVector<f64, 7>,
    inputs: &[Inputs<f64>],
) -> Result<Vec<Cost>, ergo_core::Error> {
    let mut cell = Cell::new(config, q0)?;
    Ok(inputs
        .iter()
        .map(|i| {
            let started = std::time::Instant::now();
            let out = std::hint::black_box(cell.step(i, &mut ()));
            Cost {
                seconds: started.elapsed().as_secs_f64(),
                optimised: out.diagnostics.iterations > 0,
            }
        })
        .collect())
}

/// ΔΓ once the worker settled at each optimised target: the mean over the
/// last second of each `Holding` stretch that follows a feasible plan.
fn settled(samples: &[Sample], plans: &[Plan<f64>]) -> Vec<(usize, SVector<f64, J>)> {
    let holding =
        |s: &Sample| s.state.phase == Phase::CoManipulation && s.state.step == Step::Holding;
    let mut out = Vec::new();
    let mut i = 0;
    while i < samples.len() {
        if !holding(&samples[i]) {
            i += 1;
            continue;
        }
        let start = i;
        while i < samples.len() && holding(&samples[i]) {
            i += 1;
        }
        let end_time = samples[i - 1].time;
        let window: Vec<_> = samples[start..i]
            .iter()
            .filter(|s| s.time >= end_time - 1.0)
            .filter_map(|s| s.overloading)
            .collect();
        let t0 = samples[start].time;
        let plan = plans
            .iter()
            .rposition(|p| p.target.is_some() && p.body_time.secs_f64() <= t0);
        if let (Some(p), false) = (plan, window.is_empty()) {
            let mean = window.iter().sum::<SVector<f64, J>>() / window.len() as f64;
            out.push((p, mean));
        }
    }
    out
}
