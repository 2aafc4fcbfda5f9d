//! The real control cycle over a recorded input sequence: a fresh
//! [`Cell<f32>`] steps through every record of `data/inputs.bin` and the
//! [`Digest`] of its outputs is what the board and the host compare.
//!
//! The same file is compiled into the firmware (no_std), into the host test
//! `tests/tests/firmware_cycle.rs` and into the generator
//! (`cargo run --release -p ergo-examples --bin firmware-inputs`), so all
//! three run the same code; in `f32` with nalgebra's `libm-force` the board
//! and the host compute bit-identical results.
//!
//! The recording: `q0`, the robot's joint positions at rest (7 × `f32`,
//! little-endian, [`HEADER_LEN`] bytes), then one
//! [`ergo_cell::record`] of [`RECORD_LEN`] bytes per FRI cycle from the
//! run's first cycle on.

use ergo_cell::record::{self, RECORD_LEN, RecordError};
use ergo_cell::{Cell, CellConfig, Command, Costs, Meter, Output, ROBOT_JOINTS};
use ergo_core::body::Side;
use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_core::decide::optimal_posture::Status;
use ergo_core::robot::task::State;
use ergo_core::{Error, Real, real};
use nalgebra::SVector;

/// Bytes of the recording's header: `q0`.
pub(crate) const HEADER_LEN: usize = 4 * ROBOT_JOINTS;
/// State changes a replay keeps.
pub(crate) const MAX_CHANGES: usize = 16;
/// Finished optimisations a replay keeps.
pub(crate) const MAX_PLANS: usize = 4;

/// The recording run's cell: kim2019's ([`CellConfig::kim2019`]) for the
/// 75 kg, 1.80 m man of de Leva's tables, with no overrides — what the
/// workstation's `Scenario::firmware().config()` builds in `f64`.
pub(crate) fn config<T: Real>() -> Result<CellConfig<T>, Error> {
    let subject = Anthropometry::de_leva(Sex::Male, real(75.0), real(1.80))?;
    Ok(CellConfig::kim2019(subject))
}

/// A fresh cell of the recording run: [`config`], at rest at `q0`.
pub(crate) fn cell(recording: &Recording<'_>) -> Result<Cell<f32>, Error> {
    Cell::new(&config()?, &recording.q0)
}

/// A recorded input sequence.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Recording<'a> {
    /// The robot at rest before the first cycle (rad).
    pub(crate) q0: SVector<f32, ROBOT_JOINTS>,
    records: &'a [u8],
}

/// Why a replay did not run to its end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum ReplayError {
    /// The recording's length (bytes) is not a header and whole records.
    Length(usize),
    /// The record of this step does not decode.
    Record(u32, RecordError),
    /// More state changes or plans than the digest keeps, at this step.
    Full(u32),
}

impl core::error::Error for ReplayError {}

impl core::fmt::Display for ReplayError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ReplayError::Length(n) => write!(f, "recording of {n} bytes: not a header and records"),
            ReplayError::Record(k, e) => write!(f, "record {k}: {e}"),
            ReplayError::Full(k) => {
                write!(f, "step {k}: more changes or plans than the digest keeps")
            }
        }
    }
}

impl<'a> Recording<'a> {
    /// The recording in `bytes`: the header, then whole records.
    pub(crate) fn parse(bytes: &'a [u8]) -> Result<Self, ReplayError> {
        let length = ReplayError::Length(bytes.len());
        let (header, records) = bytes.split_at_checked(HEADER_LEN).ok_or(length)?;
        if records.len() % RECORD_LEN != 0 {
            return Err(length);
        }
        let q0 = SVector::from_fn(|i, _| {
            let mut b = [0u8; 4];
            if let Some(s) = header.get(4 * i..4 * i + 4) {
                b.copy_from_slice(s);
            }
            f32::from_le_bytes(b)
        });
        Ok(Self { q0, records })
    }

    /// The records, in order.
    fn records(&self) -> impl Iterator<Item = &'a [u8; RECORD_LEN]> {
        self.records
            .chunks_exact(RECORD_LEN)
            .filter_map(|c| c.try_into().ok())
    }
}

/// One state change: the step (index into the recording) that made it and
/// the state it led to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Change {
    /// The step.
    pub(crate) step: u32,
    /// The new state.
    pub(crate) to: State,
}

/// One finished posture optimisation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Finished {
    /// The step it finished in.
    pub(crate) step: u32,
    /// The operating hand it was for.
    pub(crate) hand: Side,
    /// How it ended.
    pub(crate) status: Status,
    /// Whether its optimum became a robot target.
    pub(crate) target: bool,
    /// SQP iterations.
    pub(crate) iterations: u32,
    /// Steps it ran in.
    pub(crate) steps: u32,
    /// The optimum's objective, `f32` bits.
    pub(crate) objective: u32,
}

/// A count and a hash of values in order: FNV-1a over their `f32` bit
/// patterns, one 32-bit word at a time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Tally {
    /// How many steps added values.
    pub(crate) count: u32,
    /// The hash of every value added.
    pub(crate) hash: u64,
}

impl Tally {
    const EMPTY: Self = Self {
        count: 0,
        hash: 0xcbf2_9ce4_8422_2325,
    };

    fn add<'v>(&mut self, values: impl Iterator<Item = &'v f32>) {
        self.count += 1;
        for v in values {
            self.hash = (self.hash ^ u64::from(v.to_bits())).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

/// What a replay produced, compared bit for bit between the board and the
/// host.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Digest<'a> {
    /// Steps replayed.
    pub(crate) steps: u32,
    /// Every state change.
    pub(crate) changes: &'a [Change],
    /// Every finished optimisation.
    pub(crate) plans: &'a [Finished],
    /// The steps that commanded torques, and their torques.
    pub(crate) torques: Tally,
    /// The steps that held.
    pub(crate) holds: u32,
    /// The steps that observed ΔΓ, and its values.
    pub(crate) overloading: Tally,
}

/// The cost of the steps, in the meter's unit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Cost {
    /// Over every step.
    pub(crate) total: u64,
    /// Over every step, by stage (as the cell read the meter).
    pub(crate) stages: Costs,
    /// The most expensive step and its cost.
    pub(crate) worst: (u32, u64),
}

/// A replay's outputs, in fixed-size storage.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Replay {
    steps: u32,
    changes: [Change; MAX_CHANGES],
    n_changes: usize,
    plans: [Finished; MAX_PLANS],
    n_plans: usize,
    torques: Tally,
    holds: u32,
    overloading: Tally,
    /// The cost of the steps.
    pub(crate) cost: Cost,
}

impl Replay {
    /// The digest.
    pub(crate) fn digest(&self) -> Digest<'_> {
        Digest {
            steps: self.steps,
            changes: self.changes.get(..self.n_changes).unwrap_or(&[]),
            plans: self.plans.get(..self.n_plans).unwrap_or(&[]),
            torques: self.torques,
            holds: self.holds,
            overloading: self.overloading,
        }
    }

    /// An empty replay; `state` (any) fills the unused change slots.
    fn new(state: State) -> Self {
        let change = Change { step: 0, to: state };
        let plan = Finished {
            step: 0,
            hand: Side::Right,
            status: Status::Converged,
            target: false,
            iterations: 0,
            steps: 0,
            objective: 0,
        };
        Self {
            steps: 0,
            changes: [change; MAX_CHANGES],
            n_changes: 0,
            plans: [plan; MAX_PLANS],
            n_plans: 0,
            torques: Tally::EMPTY,
            holds: 0,
            overloading: Tally::EMPTY,
            cost: Cost::default(),
        }
    }

    /// Adds step `k`'s output, which cost `cost`.
    fn add(&mut self, k: u32, out: &Output<f32>, cost: u64) -> Result<(), ReplayError> {
        self.steps = k + 1;
        match &out.command {
            Command::Torque(t) => self.torques.add(t.iter()),
            Command::Hold(_) => self.holds += 1,
        }
        if let Some(o) = &out.diagnostics.overloading {
            self.overloading.add(o.iter());
        }
        if let Some(t) = &out.transition {
            let slot = self.changes.get_mut(self.n_changes);
            *slot.ok_or(ReplayError::Full(k))? = Change { step: k, to: t.to };
            self.n_changes += 1;
        }
        if let Some(p) = &out.plan {
            let slot = self.plans.get_mut(self.n_plans);
            *slot.ok_or(ReplayError::Full(k))? = Finished {
                step: k,
                hand: p.hand,
                status: p.status,
                target: p.target.is_some(),
                iterations: u32::try_from(p.iterations).unwrap_or(u32::MAX),
                steps: u32::try_from(p.steps).unwrap_or(u32::MAX),
                objective: p.after.objective.to_bits(),
            };
            self.n_plans += 1;
        }
        let (c, s) = (&mut self.cost, &out.diagnostics.costs);
        c.total = c.total.wrapping_add(cost);
        c.stages.observe = c.stages.observe.wrapping_add(s.observe);
        c.stages.decide = c.stages.decide.wrapping_add(s.decide);
        c.stages.act = c.stages.act.wrapping_add(s.act);
        if cost > c.worst.1 {
            c.worst = (k, cost);
        }
        Ok(())
    }
}

/// Steps `cell`, fresh, through every record of `recording`, reading
/// `meter` before and after each step.
pub(crate) fn replay(
    cell: &mut Cell<f32>,
    recording: &Recording<'_>,
    meter: &mut impl Meter,
) -> Result<Replay, ReplayError> {
    let mut r = Replay::new(cell.state());
    for (k, bytes) in (0u32..).zip(recording.records()) {
        let inputs = record::decode::<f32>(bytes).map_err(|e| ReplayError::Record(k, e))?;
        let before = meter.read();
        let out = cell.step(&inputs, meter);
        let cost = meter.read().wrapping_sub(before);
        r.add(k, &out, cost)?;
    }
    Ok(r)
}
