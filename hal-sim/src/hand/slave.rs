//! The simulated hand as a CANopen node: NMT states with boot-up, heartbeat
//! producer and consumer (the qb watchdog, fact sheet section 2.7), the SDO
//! server over [`Dictionary`], TPDO1 on SYNC and RPDO1 on receipt, EMCY, the
//! CiA 402 [`Drive`], the 1 kHz [`dynamics`](super::dynamics), and fault
//! injection: the shared vocabulary of [`faults`](crate::faults) on the
//! frames it receives and on those it sends, each direction through a
//! [`Link`] in the caller's time (a silent node is a send stall over all
//! of time), value faults on the position feedback of TPDO1 (ticks: a
//! spike adds `spike_size` ticks, a NaN reads as 0), and an over-current
//! fault.

use embedded_can::Frame;
use ergo_core::time::Instant;
use ergo_softhand::CanFrame;
use ergo_softhand::cia402::{State, mode, status};
use ergo_softhand::wire::cob::{self, Cob};
use ergo_softhand::wire::emcy::{self, Code, register};
use ergo_softhand::wire::heartbeat::{self, State as NmtState};
use ergo_softhand::wire::sdo::{AbortCode, Request, Response};
use ergo_softhand::wire::{nmt, sync};

use super::bus::Port;
use super::drive::Drive;
use super::dynamics::{Hand, Mechanics, Object};
use super::od::{Dictionary, Identity};
use crate::faults::{FaultCounts, Faults};
use crate::link::Link;

/// Statusword bit 10 (target reached) within this many ticks of the target.
const TARGET_WINDOW: f64 = 100.0;

/// Frames handled per step at most (a bound on a flooded bus).
const MAX_RX_PER_STEP: usize = 256;

/// How the simulated hand is built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HandParams {
    /// Node-ID. Default 5.
    pub node: u8,
    /// Identity object 0x1018.
    pub identity: Identity,
    /// Motor rated current 0x6075, mA. Default 2000.
    pub rated_ma: u32,
    /// The mechanics.
    pub mechanics: Mechanics,
}

impl Default for HandParams {
    fn default() -> Self {
        Self {
            node: 5,
            identity: Identity {
                vendor: 0x0000_0E60,
                product: 0x0000_5348,
                revision: 0x0002_0001,
                serial: 0x0001_0001,
            },
            rated_ma: 2000,
            mechanics: Mechanics::default(),
        }
    }
}

/// Counters of the simulated node.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SimCounters {
    /// Frames received and handled.
    pub received: u64,
    /// RPDOs not applied (wrong length, PDO disabled, wrong NMT state).
    pub rpdo_rejected: u64,
    /// SDO requests answered with an abort.
    pub sdo_aborts: u64,
    /// Receive queue overruns.
    pub overruns: u64,
}

/// The simulated hand on a [`Port`] of the in-process bus.
#[derive(Debug)]
pub struct SimHand {
    port: Port,
    params: HandParams,
    od: Dictionary,
    nmt: NmtState,
    drive: Drive,
    hand: Hand,
    object: Option<Object>,
    rx: Link<CanFrame>,
    tx: Link<CanFrame>,
    now_us: u64,
    next_heartbeat_us: u64,
    master_seen_us: Option<u64>,
    quick_stop_target: i32,
    counters: SimCounters,
}

impl SimHand {
    /// A hand on `port`; it boots (sends its boot-up message) at the first
    /// [`SimHand::step`].
    #[must_use]
    pub fn new(port: Port, params: HandParams) -> Self {
        Self {
            port,
            od: Dictionary::new(params.identity, params.rated_ma, params.node),
            params,
            nmt: NmtState::Unknown(0xFF),
            drive: Drive::new(),
            hand: Hand::default(),
            object: None,
            rx: Link::new(Faults::default()),
            tx: Link::new(Faults::default()),
            now_us: 0,
            next_heartbeat_us: 0,
            master_seen_us: None,
            quick_stop_target: 0,
            counters: SimCounters::default(),
        }
    }

    /// Puts an object between the fingers (or removes it with `None`).
    pub fn set_object(&mut self, object: Option<Object>) {
        self.object = object;
    }

    /// The faults on the frames the hand receives (`rx`) and sends (`tx`,
    /// whose value faults act on the TPDO's position feedback), from now
    /// on, each generator restarted from its seed; frames already delayed
    /// stay on their way, the counters go on.
    pub fn set_faults(&mut self, rx: Faults, tx: Faults) {
        self.rx.set_faults(rx);
        self.tx.set_faults(tx);
    }

    /// What the faults did to the frames received.
    #[must_use]
    pub fn rx_faults(&self) -> &FaultCounts {
        self.rx.counts()
    }

    /// What the faults did to the frames sent.
    #[must_use]
    pub fn tx_faults(&self) -> &FaultCounts {
        self.tx.counts()
    }

    /// Injects an over-current: the drive faults (motor off), the error
    /// register gets the current bit, and EMCY 0x2310 is sent.
    pub fn inject_over_current(&mut self) {
        self.drive.fault();
        self.od.error_register |= register::GENERIC | register::CURRENT;
        self.emcy(Code::OverCurrent);
    }

    /// The object dictionary.
    #[must_use]
    pub fn dictionary(&self) -> &Dictionary {
        &self.od
    }

    /// The NMT state.
    #[must_use]
    pub fn nmt_state(&self) -> NmtState {
        self.nmt
    }

    /// The CiA 402 state.
    #[must_use]
    pub fn drive_state(&self) -> State {
        self.drive.state()
    }

    /// The mechanics' state (closure, velocity, current).
    #[must_use]
    pub fn hand(&self) -> &Hand {
        &self.hand
    }

    /// The counters.
    #[must_use]
    pub fn counters(&self) -> &SimCounters {
        &self.counters
    }

    /// One step at `now_us` (µs of the caller's clock): boot if needed,
    /// pass the frames due to the bus, handle received frames, check the
    /// master's heartbeat, advance the mechanics, send the heartbeat.
    pub fn step(&mut self, now_us: u64) {
        let dt = now_us.saturating_sub(self.now_us).min(10_000) as f64 * 1e-6;
        self.now_us = now_us;
        self.transmit_due();
        if self.nmt == NmtState::Unknown(0xFF) {
            self.boot(false);
        }
        let now = self.now();
        for _ in 0..MAX_RX_PER_STEP {
            match self.port.try_receive() {
                Ok(Some(f)) => self.rx.send(now, f),
                Ok(None) => break,
                Err(_) => self.counters.overruns += 1,
            }
        }
        for _ in 0..MAX_RX_PER_STEP {
            let Some(f) = self.rx.recv(now) else {
                break;
            };
            self.on_frame(&f);
        }
        self.watch_master();
        self.drive.settle();
        self.mechanics(dt);
        self.heartbeat();
    }

    fn now(&self) -> Instant {
        Instant::from_micros(self.now_us)
    }

    /// Sends a frame through the send link, and what is due on the bus.
    fn send(&mut self, cob_id: u16, data: &[u8]) {
        if let Some(f) = CanFrame::standard(cob_id, data) {
            self.tx.send(self.now(), f);
        }
        self.transmit_due();
    }

    fn transmit_due(&mut self) {
        while let Some(f) = self.tx.recv(self.now()) {
            self.port.send(&f);
        }
    }

    /// Initialisation: power-on values, boot-up message, Pre-operational.
    fn boot(&mut self, communication_only: bool) {
        let node = self.params.node;
        if communication_only {
            self.od.reset_communication(node);
        } else {
            self.od = Dictionary::new(self.params.identity, self.params.rated_ma, node);
            self.drive = Drive::new();
        }
        self.master_seen_us = None;
        self.nmt = NmtState::PreOperational;
        self.next_heartbeat_us = self.now_us;
        self.send(cob::HEARTBEAT + u16::from(node), &[0x00]);
    }

    fn on_frame(&mut self, f: &CanFrame) {
        self.counters.received += 1;
        let Some(id) = f.cob_id().filter(|_| !f.is_remote_frame()) else {
            return;
        };
        let node = self.params.node;
        let data = f.data();
        let operational = self.nmt == NmtState::Operational;
        let stopped = self.nmt == NmtState::Stopped;
        match Cob::classify(id) {
            Cob::Nmt => self.on_nmt(data),
            Cob::Sync if operational && sync::Repr::parse(data).is_ok() => self.on_sync(),
            Cob::SdoRequest(n) if n == node && !stopped => self.on_sdo(data),
            Cob::Rpdo { pdo: 1, node: n } if n == node => {
                if !(operational && self.od.apply_rpdo(data)) {
                    self.counters.rpdo_rejected += 1;
                } else {
                    self.on_controlword();
                }
            }
            Cob::Heartbeat(n) if u32::from(n) == self.od.consumer >> 16 => {
                self.master_seen_us = Some(self.now_us);
            }
            _ => {}
        }
    }

    fn on_nmt(&mut self, data: &[u8]) {
        let Ok(cmd) = nmt::Repr::parse(data) else {
            return;
        };
        if !cmd.addresses(self.params.node) {
            return;
        }
        match cmd.command {
            nmt::Command::Start => self.nmt = NmtState::Operational,
            nmt::Command::Stop => self.nmt = NmtState::Stopped,
            nmt::Command::EnterPreOperational => self.nmt = NmtState::PreOperational,
            nmt::Command::ResetNode => self.boot(false),
            nmt::Command::ResetCommunication => self.boot(true),
            nmt::Command::Unknown(_) => {}
        }
    }

    fn on_sdo(&mut self, data: &[u8]) {
        let Ok(req) = Request::parse(data) else {
            return;
        };
        let object = req.object();
        let resp = match req {
            Request::Upload { object } => match self.od.read(object) {
                Ok(value) => Response::Upload { object, value },
                Err(code) => Response::Abort { object, code },
            },
            Request::Download { object, value } => match self.od.write(object, value) {
                Ok(()) => {
                    if object == ergo_softhand::cia402::od::CONTROLWORD {
                        self.on_controlword();
                    }
                    Response::DownloadAck { object }
                }
                Err(code) => Response::Abort { object, code },
            },
            Request::Abort { .. } => return,
            Request::Other { .. } => Response::Abort {
                object,
                code: AbortCode::BadCommand,
            },
        };
        if matches!(resp, Response::Abort { .. }) {
            self.counters.sdo_aborts += 1;
        }
        let mut buf = [0; 8];
        if resp.emit(&mut buf).is_ok() {
            self.send(cob::SDO_TX + u16::from(self.params.node), &buf);
        }
    }

    fn on_controlword(&mut self) {
        let was = self.drive.state();
        let _ = self.drive.control(self.od.controlword);
        if was != State::QuickStopActive && self.drive.state() == State::QuickStopActive {
            self.quick_stop_target = self.od.position;
        }
        self.update_statusword();
    }

    fn on_sync(&mut self) {
        if self.od.tpdo.kind == 0 || self.od.tpdo.kind > 240 {
            return;
        }
        self.update_statusword();
        // The position feedback as the value faults report it.
        let position = self.od.position;
        let mut reported = [f64::from(position)];
        self.tx.values(self.now(), &mut reported);
        self.od.position = reported[0].round() as i32;
        let data = self.od.tpdo_data();
        self.od.position = position;
        if let Some(data) = data {
            self.send(cob::TPDO1 + u16::from(self.params.node), &data);
        }
    }

    fn update_statusword(&mut self) {
        let mut sw = self.drive.state().statusword_bits() | status::REMOTE;
        if self.drive.powered() || self.drive.state() == State::SwitchedOn {
            sw |= status::VOLTAGE_ENABLED;
        }
        if self.hand.limited {
            sw |= status::INTERNAL_LIMIT;
        }
        if (f64::from(self.od.target) - self.hand.q).abs() < TARGET_WINDOW {
            sw |= status::TARGET_REACHED;
        }
        self.od.statusword = sw;
    }

    /// The heartbeat consumer: on expiry EMCY 0x8130 and the 0x6007 action.
    fn watch_master(&mut self) {
        let timeout_us = u64::from(self.od.consumer & 0xFFFF) * 1000;
        let Some(seen) = self.master_seen_us else {
            return;
        };
        if timeout_us == 0 || self.now_us.saturating_sub(seen) <= timeout_us {
            return;
        }
        self.master_seen_us = None;
        self.od.error_register |= register::GENERIC | register::COMMUNICATION;
        self.emcy(Code::HeartbeatLost);
        match self.od.abort_option {
            1 => self.drive.fault(),
            2 => self.drive.disable_voltage(),
            3 => self.drive.quick_stop(),
            _ => {}
        }
        self.update_statusword();
    }

    fn emcy(&mut self, code: Code) {
        let e = emcy::Repr {
            code,
            register: self.od.error_register,
            manufacturer: [0; 5],
        };
        let mut buf = [0; 8];
        if e.emit(&mut buf).is_ok() {
            self.send(cob::EMCY + u16::from(self.params.node), &buf);
        }
    }

    fn mechanics(&mut self, dt: f64) {
        let (lo, hi) = self.od.limits;
        let target = match self.drive.state() {
            State::OperationEnabled if self.od.mode == mode::CYCLIC_SYNC_POSITION => {
                Some(f64::from(self.od.target.clamp(lo, hi.max(lo))))
            }
            State::OperationEnabled => Some(self.hand.q),
            State::QuickStopActive => Some(f64::from(self.quick_stop_target)),
            _ => None,
        };
        let i_max = f64::from(self.od.max_current) * f64::from(self.od.rated_ma) / 1000.0;
        self.hand
            .step(&self.params.mechanics, self.object, target, i_max, dt);
        self.od.position = self.hand.q.round() as i32;
        let permille = self.hand.i * 1000.0 / f64::from(self.od.rated_ma.max(1));
        self.od.current = permille.round().clamp(-32768.0, 32767.0) as i16;
        self.update_statusword();
    }

    fn heartbeat(&mut self) {
        let period_us = u64::from(self.od.producer_ms) * 1000;
        if period_us == 0 || self.now_us < self.next_heartbeat_us {
            return;
        }
        self.next_heartbeat_us = self.now_us + period_us;
        let mut buf = [0; 1];
        if heartbeat::Repr::heartbeat(self.nmt).emit(&mut buf).is_ok() {
            self.send(cob::HEARTBEAT + u16::from(self.params.node), &buf);
        }
    }
}
