//! What one run of the cell does: the subject, the script of the worker's
//! actions and the faults to inject. The cell's geometry is kim2019's
//! ([`CellConfig::kim2019`]).

use ergo_cell::CellConfig;
use ergo_core::body::Side;
use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_hal_sim::worker::{WorkerConfig, WorkerEvent};
use nalgebra::Vector2;

use crate::world::PERIOD_MS;

/// A window of time (s) in which a fault is injected.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// Start (s).
    pub from: f64,
    /// End (s).
    pub to: f64,
}

/// Faults to inject.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Faults {
    /// The suit stops streaming in this window.
    pub suit_stall: Option<Window>,
    /// The LBR ignores the client's replies with this probability in this
    /// window: 0.5 drops the FRI quality to FAIR (the session holds), 0.9
    /// to POOR (the controller aborts the overlay).
    pub fri_loss: Option<(Window, f64)>,
}

/// When the worker does what (s from the start).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timeline {
    /// The worker picks the tool up (right hand).
    pub pick_tool: f64,
    /// The worker moves the tool to the left hand.
    pub switch_hands: f64,
    /// The worker steps 25 cm to the left.
    pub step: f64,
    /// The worker pushes the part along the robot's y axis.
    pub push: f64,
    /// The run ends.
    pub end: f64,
}

/// One run.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Subject number (for names and seeds).
    pub subject: usize,
    /// The worker's sex, body mass (kg) and body (stature inside).
    pub sex: Sex,
    /// See `sex`.
    pub mass: f64,
    /// See `sex`.
    pub anthropometry: Anthropometry<f64>,
    /// The tool: the polisher of kim2019 (3 kg).
    pub tool_mass: f64,
    /// The script.
    pub timeline: Timeline,
    /// Retargeting dead zone (m) and delay (s) (kim2019: 5 cm, 3 s).
    pub dead_zone: f64,
    /// See `dead_zone`.
    pub delay: f64,
    /// Faults.
    pub faults: Faults,
    /// The LBR's FRI send period (ms, 1-10; kim2019: 2): the cell's cycle,
    /// and the hand driver's and the worker's step.
    pub fri_period_ms: u32,
}

impl Scenario {
    /// The default subject (75 kg, 1.80 m man) through the whole task.
    pub fn standard() -> Self {
        Self::subject(0, Sex::Male, 75.0, 1.80)
    }

    /// Subject `n` with the given body, through the whole task.
    pub fn subject(subject: usize, sex: Sex, mass: f64, stature: f64) -> Self {
        Self {
            subject,
            sex,
            mass,
            anthropometry: Anthropometry::de_leva(sex, mass, stature)
                .unwrap_or_else(|_| default_body()),
            tool_mass: 3.0,
            timeline: Timeline {
                pick_tool: 1.0,
                switch_hands: 17.0,
                step: 25.0,
                push: 36.0,
                end: 47.0,
            },
            dead_zone: 0.05,
            delay: 3.0,
            faults: Faults::default(),
            fri_period_ms: PERIOD_MS,
        }
    }

    /// The standard subject on a compressed script (retargeting delay 1 s),
    /// for the integration test. After the push at 26 s the part takes
    /// about 7.6 s back to its place (measured: 26.3 → 33.9 s) and the hand
    /// then opens; the end at 38 s leaves some 4 s of margin (with the end
    /// at 34 s, a CI run stopped with the hand still opening).
    pub fn short() -> Self {
        let mut s = Self::standard();
        s.timeline = Timeline {
            pick_tool: 0.5,
            switch_hands: 14.0,
            step: 19.0,
            push: 26.0,
            end: 38.0,
        };
        s.delay = 1.0;
        s
    }

    /// The first 8.6 s of the standard run, with the LBR at a 5 ms FRI
    /// period: the firmware smoke's recorded input sequence (`cargo run
    /// --release -p ergo-examples --bin firmware-inputs`), from the start
    /// through the first posture optimisation, its target and the start of
    /// the approach to it (at about 8.15 s). At 5 ms the whole run passes
    /// through the same states as at 2 ms with the same ΔΓ table; from 8 ms
    /// on, the impedance torques of the wrist joints oscillate at their
    /// limits (measured with `workstation --virtual-time --fri-period N`).
    pub fn firmware() -> Self {
        let mut s = Self::standard();
        s.fri_period_ms = 5;
        s.timeline.end = 8.6;
        s
    }

    /// The ten subjects of `--subjects`: anthropometrics spread like kim2019's
    /// (eight men, two women; 79.6 ± 10.9 kg, 178.4 ± 5.5 cm), deterministic.
    pub fn subjects(n: usize) -> Vec<Self> {
        // Standardised offsets of a fixed spread, cycled.
        const Z: [f64; 10] = [0.0, 1.2, -0.8, 0.5, -1.4, 0.9, -0.3, 1.6, -1.1, 0.3];
        (0..n)
            .map(|i| {
                let (zm, zs) = (Z[i % 10], Z[(i + 3) % 10]);
                let sex = if i % 5 == 4 { Sex::Female } else { Sex::Male };
                Self::subject(i, sex, 79.6 + 10.9 * zm, 1.784 + 0.055 * zs)
            })
            .collect()
    }
}

impl Scenario {
    /// The FRI send period (s).
    pub fn fri_period(&self) -> f64 {
        f64::from(self.fri_period_ms) * 1e-3
    }

    /// The cell's configuration: kim2019's cell for this subject, with the
    /// scenario's tool and retargeting.
    pub fn config(&self) -> CellConfig<f64> {
        let mut c = CellConfig::kim2019(self.anthropometry);
        c.tool_mass = self.tool_mass;
        c.timing.dead_zone = self.dead_zone;
        c.timing.delay = self.delay;
        c
    }

    /// The simulated worker: starts at [`WORKER_START`] with the tool on the
    /// table, picks it up (right hand), switches hands, steps to
    /// [`WORKER_STEP`] and pushes the part, on the scenario's timeline.
    pub fn worker(&self) -> WorkerConfig {
        let t = &self.timeline;
        let mut c = WorkerConfig::default_for(self.anthropometry, WORKER_START);
        c.tool_mass = self.tool_mass;
        c.operating_hand = Side::Right;
        c.events = vec![
            WorkerEvent::PickTool { t: t.pick_tool },
            WorkerEvent::SwitchHands { t: t.switch_hands },
            WorkerEvent::StepTo {
                t: t.step,
                position: WORKER_STEP,
                duration: 1.5,
            },
            WorkerEvent::Push {
                t: t.push,
                force: 30.0,
                duration: 1.0,
            },
        ];
        c
    }
}

fn default_body() -> Anthropometry<f64> {
    // 75 kg, 1.80 m is inside de Leva's tables' range.
    Anthropometry::de_leva(Sex::Male, 75.0, 1.80).expect("75 kg, 1.80 m is a valid body")
}

/// Where the worker stands at the start (pelvis x, y in the world).
pub const WORKER_START: Vector2<f64> = Vector2::new(0.0, 0.0);
/// Where the worker steps to.
pub const WORKER_STEP: Vector2<f64> = Vector2::new(0.0, 0.25);
