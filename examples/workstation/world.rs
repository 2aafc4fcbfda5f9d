//! The simulated world around the station, the same in virtual and in real
//! time: the LBR controller, the suit worn by the simulated worker, the
//! SoftHand, and how the worker reacts to the robot.

use std::error::Error;
use std::net::SocketAddr;
use std::sync::{Arc, Mutex, PoisonError};

use ergo_cell::{CellConfig, Output};
use ergo_core::robot::iiwa::{Iiwa14, IkSettings};
use ergo_fri::{ClientCommandMode, Version};
use ergo_hal_sim::faults::{Faults, Window};
use ergo_hal_sim::hand::{Bus, HandParams, Object, Port, SimHand};
use ergo_hal_sim::lbr::{LbrConfig, Overlay, Wire};
use ergo_hal_sim::suit::{Character, Suit, SuitConfig};
use ergo_hal_sim::worker::{self, SharedWorker, Worker};
use ergo_softhand::{Driver, HandConfig, Master};
use nalgebra::{SVector, Vector3};

use crate::scenario::Scenario;

/// The default FRI send period (ms): kim2019 commanded at 500 Hz.
pub const PERIOD_MS: u32 = 2;
/// Suit sample rate (Hz).
pub const SUIT_HZ: f64 = 120.0;
/// The hand's heartbeat timeout and watchdog, and (half of it) the longest
/// gap in its feedback (ms). The real-time mode runs the hand master in its
/// 500 Hz loop on a shared desktop machine, where the loop can stall for
/// tens of milliseconds; a real controller would keep the defaults (50 ms,
/// 5 cycles). Virtual time uses the same, so both modes run one cell.
const HAND_TIMEOUT_MS: u16 = 250;
/// The overlay starts at this cycle (the session first syncs).
pub const OVERLAY_START: u64 = 20;

/// Where the devices are, as addresses: in virtual time only labels.
pub const LBR_ADDR: SocketAddr = SocketAddr::new(
    std::net::IpAddr::V4(std::net::Ipv4Addr::new(127, 0, 0, 1)),
    30_200,
);
/// The suit's (virtual) address.
pub const SUIT_ADDR: SocketAddr = SocketAddr::new(
    std::net::IpAddr::V4(std::net::Ipv4Addr::new(127, 0, 0, 1)),
    9_764,
);

/// The robot's joint posture at the cell's home pose (inverse kinematics
/// from a bent-elbow seed).
pub fn home_joints(config: &CellConfig<f64>) -> Result<SVector<f64, 7>, ergo_core::Error> {
    let seed = SVector::from([0.0, 0.6, 0.0, -1.4, 0.0, 0.9, 0.0]);
    let home = &config.geometry.poses.home;
    let ik = Iiwa14::new().inverse_kinematics(home, &seed, &IkSettings::default())?;
    Ok(ik.q)
}

/// The simulated LBR: FRI 2.7 at the scenario's period, one torque overlay
/// from cycle [`OVERLAY_START`] to the end of the scenario, at rest at `q0`,
/// the scenario's reply loss.
pub fn lbr_config(s: &Scenario, q0: &SVector<f64, 7>) -> LbrConfig {
    let cycles = (s.timeline.end / s.fri_period()).round() as u64;
    let mut config = LbrConfig::new(Wire::Sunrise(Version::V2_7), cycles);
    config.send_period_ms = s.fri_period_ms;
    config.start = (*q0).into();
    config.overlays = vec![Overlay {
        start: OVERLAY_START,
        end: cycles,
        mode: ClientCommandMode::Torque,
    }];
    if let Some((w, p)) = s.faults.fri_loss {
        config.reply_faults.window = Some(Window::from_secs_f64(w.from, w.to));
        config.reply_faults.loss = p;
    }
    config
}

/// The suit streaming the simulated worker at [`SUIT_HZ`].
pub fn suit(s: &Scenario, worker: &SharedWorker) -> Result<Suit, Box<dyn Error>> {
    Ok(Suit::new(SuitConfig {
        rate_hz: SUIT_HZ,
        characters: vec![Character {
            id: 0,
            name: format!("subject {}", s.subject),
            anthropometry: s.anthropometry,
            script: worker::script(Arc::clone(worker)),
            props: 0,
            fingers: false,
        }],
        split_items: None,
        meta_every: 120,
        start_of_day_ms: 0,
    })?)
}

/// The suit's faults: the scenario's stall.
pub fn suit_faults(s: &Scenario) -> Faults {
    Faults {
        stall: s
            .faults
            .suit_stall
            .map(|w| Window::from_secs_f64(w.from, w.to)),
        ..Faults::default()
    }
}

/// The simulated worker, shared with the suit's script.
pub fn worker(s: &Scenario) -> Result<SharedWorker, Box<dyn Error>> {
    Ok(Arc::new(Mutex::new(Worker::new(s.worker())?)))
}

/// The simulated SoftHand on `bus`, with the part between its fingers.
pub fn hand(bus: &Bus) -> SimHand {
    let mut hand = SimHand::new(bus.port(), HandParams::default());
    hand.set_object(Some(Object {
        contact: 9000.0,
        stiffness: 0.5,
    }));
    hand
}

/// The hand master on `bus`, cycled once per FRI period of `s`.
pub fn hand_driver(s: &Scenario, bus: &Bus) -> Result<Driver<Port>, Box<dyn Error>> {
    let period_ms = s.fri_period_ms;
    let config = HandConfig {
        cycle_us: period_ms * 1000,
        heartbeat_timeout_ms: HAND_TIMEOUT_MS,
        hand_watchdog_ms: HAND_TIMEOUT_MS,
        max_missed_feedback: (u32::from(HAND_TIMEOUT_MS) / (2 * period_ms)) as u8,
        ..HandConfig::default()
    };
    Ok(Driver::new(bus.port(), Master::new(config)?))
}

/// The worker over one FRI period (`period`, s) up to `t` (s): follows the part while
/// the robot holds it out (the last cycle's `out`), watches the displayed
/// optimum and pushes on their script. Returns the wrench the push puts on
/// the TCP (robot base axes).
pub fn react(
    worker: &SharedWorker,
    out: Option<&Output<f64>>,
    config: &CellConfig<f64>,
    t: f64,
    period: f64,
) -> [f64; 6] {
    let base = config.geometry.robot_base;
    let d = out.map(|o| &o.diagnostics);
    let carrying = d.is_some_and(|d| d.with_worker);
    let mut w = worker.lock().unwrap_or_else(PoisonError::into_inner);
    let tcp = d.map(|d| (base * d.tcp).translation.vector);
    w.set_hand_target(tcp.filter(|_| carrying));
    w.set_guide(d.and_then(|d| d.guide).map(|(_, q)| q));
    let _ = w.step(t, period);
    let push = w.push_force(t).filter(|_| carrying);
    let f = base
        .rotation
        .inverse_transform_vector(&push.unwrap_or_else(Vector3::zeros));
    [f.x, f.y, f.z, 0.0, 0.0, 0.0]
}

/// The hand the worker holds the tool in (the perception of kim2019,
/// simulated).
pub fn tool(worker: &SharedWorker) -> Option<ergo_core::body::Side> {
    let w = worker.lock().unwrap_or_else(PoisonError::into_inner);
    w.tool().map(|(_, side)| side)
}
