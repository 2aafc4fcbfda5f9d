//! A simulated KUKA LBR controller speaking FRI over real UDP on 127.0.0.1
//! (fact sheet `shared/protocols/fri.md`): Sunrise FRI 1.14/2.5 (variant B),
//! 2.7 (variant C) or the older KRC FRI, selectable.
//!
//! Every send period (1-10 ms) it sends a monitoring message to the client
//! (when the machine delays the simulator thread past a slot, the schedule
//! slips instead of sending a burst), collects the replies, and:
//! - runs the session states, starting in MONITORING_WAIT (IDLE would make
//!   KUKA's example clients quit): WAIT → READY once the quality is GOOD or
//!   better; READY → COMMANDING_WAIT when the script starts an overlay;
//!   COMMANDING_WAIT → ACTIVE after [`SYNC_CYCLES`] consecutive replies that
//!   mirror the interpolator (with torque or wrench when the mode needs it);
//!   ACTIVE → READY when the overlay ends; READY → WAIT when the quality
//!   drops below GOOD; COMMANDING_* → WAIT when it drops to POOR (the overlay
//!   is aborted, as issue reports describe for real controllers; in FAIR the
//!   client must hold on its own); IDLE for the last
//!   [`IDLE_CYCLES`] cycles, to close the session;
//! - computes the connection quality over the last [`QUALITY_WINDOW`] cycles
//!   from the answer rate `a` (replies per expected reply) and the mean reply
//!   latency `l`, relative to the receive period `P = sendPeriod ×
//!   receiveMultiplier`. KUKA's thresholds are not public; these are ergo's:
//!   EXCELLENT if `a ≥ 0.95` and `l ≤ P/2`, GOOD if `a ≥ 0.7` and `l ≤ P`,
//!   FAIR if `a ≥ 0.4` and `l ≤ 2P`, POOR otherwise (also while fewer than
//!   10 cycles have been seen). GOOD survives 10 % loss plus a few percent
//!   of other faults, so a faulty link is still exercised in command mode;
//! - moves the joints. In position control (every mode but TORQUE, and
//!   outside COMMANDING_ACTIVE) with a first-order model
//!   `q̇ = (q_cmd − q)/τ` towards the command (the client's position in
//!   COMMANDING_ACTIVE, else the interpolator's, which holds the start
//!   pose), `q_cmd` clamped to the LBR iiwa 14 joint limits. In a TORQUE
//!   overlay in COMMANDING_ACTIVE, as FRI's joint impedance mode with
//!   stiffness and damping set to zero (kim2019, Experimental Setup:
//!   torque commands over FRI at 500 Hz, "setting the stiffness and
//!   damping gains of the FRI's default joint impedance controller to
//!   zeros"), by rigid-body dynamics of [`SimConfig::robot`]
//!   ([`ergo_core::robot::iiwa::Iiwa14`]):
//!   `M(q) q̈ + C(q, q̇) q̇ = τ_cmd + τ_ext − D_f q̇`. The controller
//!   compensates the gravity of arm and payload internally, as KUKA's does,
//!   so `g(q)` cancels; `τ_cmd` is the client's additional torque clamped to
//!   the torque limits, `τ_ext = Jᵀ w_ext` the torque of the external wrench
//!   ([`ExternalForce`]) and `D_f` a viscous joint friction
//!   ([`SimConfig::friction`]). Each cycle is integrated in
//!   [`SimConfig::substeps`] steps of semi-implicit Euler with the friction
//!   taken implicitly, `(M + h D_f) q̇⁺ = M q̇ + h (τ_cmd + τ_ext − C q̇)`,
//!   `q⁺ = q + h q̇⁺` (stable for any friction); the joint limits are hard
//!   stops (position clamped, velocity zeroed);
//! - reports the measured position, the commanded torque (the clamped
//!   client torque the controller applied), the external torque estimate
//!   `Jᵀ w_ext` (plus optional uniform noise, seeded) and the measured
//!   torque `τ_cmd + g(q) + τ_ext`, the joint torque a sensor reads with
//!   gravity held by the controller and the external torque in the sign
//!   convention that adds it to the commanded one (KUKA does not publish
//!   its convention). The external wrench acts in every mode; in position
//!   control it only shows up in the reported torques (the position
//!   controller is stiff).
//!
//! Fault injection acts on the controller → client datagrams ([`Faults`]):
//! loss, corruption (one bit flipped), duplication, reordering (a datagram is
//! held back and sent after the next one) and delay jitter (uniform), drawn
//! from a seeded generator so a run is reproducible, in every cycle or
//! only in a window of cycles ([`Faults::window`]); plus loss and
//! corruption of replies. The
//! [`Report`] logs every cycle: what was sent and delivered, and each reply
//! with its latency, so tests can check the client from the outside.
//!
//! # Example
//!
//! ```
//! use std::net::UdpSocket;
//!
//! use ergo_fri::{SessionState, Version};
//! use ergo_hal_sim::lbr::{LbrSim, SimConfig, Wire};
//!
//! // A short run with nobody answering: the controller stays in
//! // MONITORING_WAIT and closes with IDLE; the wrench handle works from here.
//! let client = UdpSocket::bind("127.0.0.1:0")?;
//! let sim = LbrSim::spawn(SimConfig::new(Wire::Sunrise(Version::V2_7), client.local_addr()?, 5))?;
//! sim.external_force().set([0.0, 5.0, 0.0, 0.0, 0.0, 0.0]);
//! let report = sim.join()?;
//! assert_eq!(report.cycles.len(), 8);
//! assert_eq!(report.cycles[0].state, SessionState::MonitoringWait);
//! assert!(report.cycles.iter().all(|c| c.torque == [0.0; 7]));
//! # Ok::<(), std::io::Error>(())
//! ```

use std::collections::VecDeque;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use ergo_core::robot::iiwa::Iiwa14;
use ergo_fri::krc::{self, CmdRepr, KrcQuality, KrcState, MsrRepr};
use ergo_fri::{
    ClientCommandMode, Command, ControlMode, DriveState, Joints, Monitoring, OperationMode,
    OverlayType, Quality, SafetyState, SessionState, Version, Wrench,
};
use nalgebra::{SMatrix, SVector, Vector3};

/// Consecutive mirroring replies COMMANDING_WAIT needs before ACTIVE.
pub const SYNC_CYCLES: u32 = 5;
/// How close (rad) a mirrored position must be to the interpolator's: KRC
/// FRI carries single-precision floats.
pub const MIRROR_TOLERANCE: f64 = 1e-6;
/// Cycles the quality is computed over.
pub const QUALITY_WINDOW: usize = 100;
/// IDLE cycles sent at the end of a run.
pub const IDLE_CYCLES: u64 = 3;

/// Which protocol the simulator speaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wire {
    /// Sunrise FRI of this version (1.14 and 2.5: variant B; 2.7: C).
    Sunrise(Version),
    /// The older KRC FRI (916-byte measurement, 376-byte command).
    Krc,
}

/// When the robot application runs an overlay motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Overlay {
    /// Cycle at which the application requests the overlay (the session
    /// enters COMMANDING_WAIT at the first READY cycle from then on).
    pub start: u64,
    /// Cycle at which the overlay motion ends.
    pub end: u64,
    /// What the client must command.
    pub mode: ClientCommandMode,
}

/// Faults applied to controller → client datagrams, each per datagram.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Faults {
    /// Probability of dropping the datagram.
    pub loss: f64,
    /// Probability of flipping one bit in it.
    pub corrupt: f64,
    /// Probability of sending it twice.
    pub duplicate: f64,
    /// Probability of holding it back until after the next one.
    pub reorder: f64,
    /// Maximum extra delay (µs), uniform in `[0, jitter_us]`.
    pub jitter_us: u64,
    /// Probability of ignoring a reply (client → controller loss).
    pub reply_loss: f64,
    /// Probability of flipping one bit of a reply before decoding it.
    pub reply_corrupt: f64,
    /// Seed of the fault generator.
    pub seed: u64,
    /// The cycles `[from, to)` in which the faults act; `None`: all cycles.
    pub window: Option<(u64, u64)>,
}

impl Faults {
    /// Whether the faults act in cycle `k`.
    fn active(&self, k: u64) -> bool {
        self.window.is_none_or(|(from, to)| (from..to).contains(&k))
    }
}

/// A simulator run.
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// Protocol.
    pub wire: Wire,
    /// Send period (ms, 1-10).
    pub send_period_ms: u32,
    /// `receiveMultiplier` announced to the client (≥ 1).
    pub receive_multiplier: u32,
    /// Local address (port 0 picks one).
    pub bind: SocketAddr,
    /// The client's address.
    pub client: SocketAddr,
    /// Cycles to run before the closing IDLE cycles.
    pub cycles: u64,
    /// Overlay motions, in order.
    pub overlays: Vec<Overlay>,
    /// Joint model time constant τ (s).
    pub time_constant_s: f64,
    /// Start pose, also the interpolator's path (rad).
    pub start: Joints,
    /// Faults.
    pub faults: Faults,
    /// First monitoring sequence counter (the real start is UNKNOWN).
    pub first_sequence: u32,
    /// The arm with its tool (TCP and payload) for the torque-mode dynamics
    /// and the reported torques.
    pub robot: Iiwa14<f64>,
    /// Viscous joint friction `D_f` of the torque-mode dynamics (N·m·s/rad,
    /// every joint).
    pub friction: f64,
    /// Integration steps per cycle of the torque-mode dynamics (≥ 1).
    pub substeps: u32,
    /// Amplitude (N·m) of the uniform noise on the reported external torque.
    pub external_torque_noise: f64,
}

/// Standard gravity (m/s², ISO 80000-3), along −z of the robot base.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// The joint damping of the iiwa_stack description
/// (`iiwa_description/urdf/iiwa14.xacro`, `joint_damping`), N·m·s/rad.
pub const IIWA_STACK_JOINT_DAMPING: f64 = 0.5;

impl SimConfig {
    /// A fault-free run speaking `wire` to `client` for `cycles` cycles:
    /// 1 ms period, receive multiplier 1, τ = 20 ms, no overlay; the bare
    /// arm (TCP at the flange, no payload), friction
    /// [`IIWA_STACK_JOINT_DAMPING`], 10 substeps (100 µs at 1 ms), no noise.
    pub fn new(wire: Wire, client: SocketAddr, cycles: u64) -> Self {
        Self {
            wire,
            send_period_ms: 1,
            receive_multiplier: 1,
            bind: SocketAddr::from(([127, 0, 0, 1], 0)),
            client,
            cycles,
            overlays: Vec::new(),
            time_constant_s: 0.02,
            start: [0.0, 0.5, 0.0, -1.2, 0.0, 0.8, 0.0],
            faults: Faults::default(),
            first_sequence: 0,
            robot: Iiwa14::new(),
            friction: IIWA_STACK_JOINT_DAMPING,
            substeps: 10,
            external_torque_noise: 0.0,
        }
    }
}

/// A handle on the external wrench acting on the simulated arm, settable
/// from any thread: force and moment at the TCP, base-frame axes (N, N·m).
/// A non-finite wrench acts as zero.
#[derive(Debug, Clone, Default)]
pub struct ExternalForce(Arc<Mutex<[f64; 6]>>);

impl ExternalForce {
    /// Sets the wrench `[fx, fy, fz, mx, my, mz]` from the next substep on.
    pub fn set(&self, wrench: [f64; 6]) {
        *self.0.lock().unwrap_or_else(|e| e.into_inner()) = wrench;
    }

    /// The current wrench (zero if it is not finite).
    pub fn get(&self) -> [f64; 6] {
        let w = *self.0.lock().unwrap_or_else(|e| e.into_inner());
        if w.iter().all(|x| x.is_finite()) {
            w
        } else {
            [0.0; 6]
        }
    }
}

/// A reply the simulator received.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reply {
    /// Monitoring counter it reflects.
    pub reflected: u32,
    /// The client's own counter.
    pub client_sequence: u32,
    /// Commanded joint positions, if any.
    pub position: Option<Joints>,
    /// Commanded torques, if any.
    pub torque: Option<Joints>,
    /// Commanded wrench, if any.
    pub wrench: Option<Wrench>,
    /// Time from the first send of the reflected message to this reply (µs).
    pub latency_us: u64,
    /// Session state of the reflected message.
    pub state: SessionState,
}

/// One cycle of the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleLog {
    /// Monitoring sequence counter.
    pub sequence: u32,
    /// Session state sent.
    pub state: SessionState,
    /// Quality sent.
    pub quality: Quality,
    /// Interpolator position sent.
    pub ipo: Joints,
    /// Measured position sent.
    pub measured: Joints,
    /// Position the controller commanded to its joints this cycle.
    pub commanded: Joints,
    /// Additional torque the controller applied this cycle (the client's,
    /// clamped to the torque limits), N·m.
    pub torque: Joints,
    /// External torque `Jᵀ w_ext` this cycle (without noise), N·m.
    pub external_torque: Joints,
    /// Order in which the first intact copy reached the client's socket
    /// (index over all datagrams sent), `None` if no intact copy was sent.
    pub delivered: Option<u64>,
}

/// Fault counters of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FaultCounts {
    /// Datagrams dropped.
    pub lost: u64,
    /// Datagrams corrupted.
    pub corrupted: u64,
    /// Datagrams duplicated.
    pub duplicated: u64,
    /// Datagrams reordered.
    pub reordered: u64,
    /// Datagrams delayed.
    pub delayed: u64,
    /// Replies ignored.
    pub replies_lost: u64,
    /// Replies corrupted.
    pub replies_corrupted: u64,
}

/// What happened in a run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Report {
    /// Every cycle.
    pub cycles: Vec<CycleLog>,
    /// Every accepted reply, in arrival order.
    pub replies: Vec<Reply>,
    /// Replies that did not decode (or decoded with the wrong identifier).
    pub bad_replies: u64,
    /// Overlays aborted because the quality dropped.
    pub aborted_overlays: u64,
    /// Faults injected.
    pub faults: FaultCounts,
}

impl Report {
    /// Latencies of all replies (µs).
    pub fn latencies_us(&self) -> Vec<u64> {
        self.replies.iter().map(|r| r.latency_us).collect()
    }

    /// The states the session went through, consecutive repeats removed.
    pub fn state_sequence(&self) -> Vec<SessionState> {
        let mut out: Vec<SessionState> = Vec::new();
        for c in &self.cycles {
            if out.last() != Some(&c.state) {
                out.push(c.state);
            }
        }
        out
    }
}

/// A running simulator thread.
#[derive(Debug)]
pub struct LbrSim {
    addr: SocketAddr,
    external: ExternalForce,
    stop: Arc<AtomicBool>,
    thread: JoinHandle<std::io::Result<Report>>,
}

impl LbrSim {
    /// Binds the socket and starts the controller thread.
    pub fn spawn(config: SimConfig) -> std::io::Result<Self> {
        let invalid = |what| Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, what));
        if !(1..=10).contains(&config.send_period_ms) {
            return invalid("send_period_ms must be 1-10");
        }
        if config.receive_multiplier == 0 {
            return invalid("receive_multiplier must be at least 1");
        }
        if !(config.time_constant_s.is_finite() && config.time_constant_s > 0.0) {
            return invalid("time_constant_s must be finite and positive");
        }
        if !(config.friction.is_finite() && config.friction >= 0.0) {
            return invalid("friction must be finite and not negative");
        }
        if config.substeps == 0 {
            return invalid("substeps must be at least 1");
        }
        let noise = config.external_torque_noise;
        if !(noise.is_finite() && noise >= 0.0) {
            return invalid("external_torque_noise must be finite and not negative");
        }
        let socket = UdpSocket::bind(config.bind)?;
        let addr = socket.local_addr()?;
        let stop = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&stop);
        let external = ExternalForce::default();
        let wrench = external.clone();
        let thread =
            std::thread::spawn(move || Controller::new(config, socket, flag, wrench).run());
        Ok(Self {
            addr,
            external,
            stop,
            thread,
        })
    }

    /// The handle on the external wrench at the TCP.
    pub fn external_force(&self) -> ExternalForce {
        self.external.clone()
    }

    /// The controller's address (give it to the client).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Asks the run to end after the current cycle.
    pub fn stop(&self) {
        self.stop.store(true, Ordering::Relaxed);
    }

    /// Waits for the run to end and returns its report.
    pub fn join(self) -> std::io::Result<Report> {
        self.thread
            .join()
            .unwrap_or_else(|_| Err(std::io::Error::other("simulator thread panicked")))
    }
}

/// LBR iiwa 14 R820 axis ranges (rad), KUKA's specification.
/// xorshift64*: a small seeded generator for the faults.
#[derive(Debug)]
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    fn chance(&mut self, p: f64) -> bool {
        p > 0.0 && (self.next() >> 11) as f64 / (1u64 << 53) as f64 <= p
    }

    fn below(&mut self, n: u64) -> u64 {
        if n == 0 { 0 } else { self.next() % n }
    }

    /// Uniform in `[−a, a]`.
    fn symmetric(&mut self, a: f64) -> f64 {
        a * (2.0 * (self.next() >> 11) as f64 / (1u64 << 53) as f64 - 1.0)
    }
}

/// Receiver thread: timestamps every datagram from the client on arrival.
fn receive(
    socket: &UdpSocket,
    client: SocketAddr,
    done: &AtomicBool,
    tx: &Sender<(Instant, Vec<u8>)>,
) -> std::io::Result<()> {
    socket.set_read_timeout(Some(Duration::from_millis(50)))?;
    let mut buf = [0u8; 1500];
    while !done.load(Ordering::Relaxed) {
        match socket.recv_from(&mut buf) {
            Ok((n, from)) if from == client => {
                if tx.send((Instant::now(), buf[..n].to_vec())).is_err() {
                    return Ok(());
                }
            }
            Ok(_) => {}
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

/// The torques a monitoring message reports.
struct Torques {
    measured: Joints,
    external: Joints,
}

struct Pending {
    due: Instant,
    bytes: Vec<u8>,
    sequence: u32,
    intact: bool,
}

struct Controller {
    config: SimConfig,
    socket: UdpSocket,
    stop: Arc<AtomicBool>,
    done: Arc<AtomicBool>,
    rng: Rng,
    report: Report,
    outbox: Vec<Pending>,
    held_back: Option<Pending>,
    sent_count: u64,
    state: SessionState,
    quality: Quality,
    answered: VecDeque<Option<u64>>,
    synced: u32,
    overlay: usize,
    q: Joints,
    qd: Joints,
    q_cmd: Joints,
    external: ExternalForce,
    noise: Rng,
    torque: Joints,
    external_torque: Joints,
    client_position: Option<Joints>,
    client_torque: Joints,
    last_client_sequence: u32,
    sent_at: VecDeque<(u32, Instant, SessionState)>,
    answered_this_cycle: Option<u64>,
    /// The current cycle.
    cycle: u64,
}

impl Controller {
    fn new(
        config: SimConfig,
        socket: UdpSocket,
        stop: Arc<AtomicBool>,
        external: ExternalForce,
    ) -> Self {
        let seed = config.faults.seed | 1;
        let start = config.start;
        Self {
            config,
            socket,
            stop,
            done: Arc::new(AtomicBool::new(false)),
            rng: Rng(seed),
            report: Report::default(),
            outbox: Vec::new(),
            held_back: None,
            sent_count: 0,
            state: SessionState::MonitoringWait,
            quality: Quality::Poor,
            answered: VecDeque::new(),
            synced: 0,
            overlay: 0,
            q: start,
            qd: [0.0; 7],
            q_cmd: start,
            external,
            // A stream of its own, so noise leaves the fault sequence alone.
            noise: Rng(seed ^ 0x9E37_79B9_7F4A_7C15),
            torque: [0.0; 7],
            external_torque: [0.0; 7],
            client_position: None,
            client_torque: [0.0; 7],
            last_client_sequence: 0,
            sent_at: VecDeque::new(),
            answered_this_cycle: None,
            cycle: 0,
        }
    }

    fn period(&self) -> Duration {
        Duration::from_millis(u64::from(self.config.send_period_ms))
    }

    fn run(mut self) -> std::io::Result<Report> {
        let (tx, replies) = mpsc::channel();
        let receiver = {
            let socket = self.socket.try_clone()?;
            let (client, stop) = (self.config.client, Arc::clone(&self.done));
            std::thread::spawn(move || receive(&socket, client, &stop, &tx))
        };
        let result = self.cycles(&replies);
        self.done.store(true, Ordering::Relaxed);
        let received = receiver
            .join()
            .unwrap_or_else(|_| Err(std::io::Error::other("receiver thread panicked")));
        result.and(received).map(|()| self.report)
    }

    fn cycles(&mut self, replies: &Receiver<(Instant, Vec<u8>)>) -> std::io::Result<()> {
        let total = self.config.cycles + IDLE_CYCLES;
        let mut cycle_start = Instant::now();
        for k in 0..total {
            if self.stop.load(Ordering::Relaxed) {
                break;
            }
            for (at, mut bytes) in replies.try_iter() {
                self.reply(&mut bytes, at);
            }
            self.cycle = k;
            self.advance(k);
            let sequence = self.config.first_sequence.wrapping_add(k as u32);
            let datagram = self.monitoring(sequence)?;
            self.report.cycles.push(self.log(sequence));
            self.sent_at
                .push_back((sequence, Instant::now(), self.state));
            if self.sent_at.len() > QUALITY_WINDOW {
                self.sent_at.pop_front();
            }
            self.inject(datagram, sequence, Instant::now());
            self.serve_until(cycle_start + self.period())?;
            // A real controller never sends a burst: if this thread was
            // descheduled past the next slot, the next cycle starts now.
            cycle_start =
                (cycle_start + self.period()).max(Instant::now() - Duration::from_micros(100));
        }
        self.flush()
    }

    /// State machine, quality and joint model, at the start of cycle `k`.
    fn advance(&mut self, k: u64) {
        if k > 0 {
            self.answered.push_back(self.answered_this_cycle.take());
            if self.answered.len() > QUALITY_WINDOW {
                self.answered.pop_front();
            }
        }
        self.quality = self.compute_quality();
        if k >= self.config.cycles {
            self.state = SessionState::Idle;
        } else {
            self.transition(k);
        }
        let ipo = self.config.start;
        let target = match (self.state, self.client_position) {
            (SessionState::CommandingActive, Some(q)) => q,
            _ => ipo,
        };
        let (lo, hi) = (self.config.robot.q_min, self.config.robot.q_max);
        self.q_cmd = core::array::from_fn(|i| target[i].clamp(lo[i], hi[i]));
        let max = self.config.robot.torque_max;
        self.torque = core::array::from_fn(|i| self.client_torque[i].clamp(-max[i], max[i]));
        let torque_control = self.state == SessionState::CommandingActive
            && self.mode() == ClientCommandMode::Torque;
        if torque_control {
            self.integrate_dynamics();
        } else {
            self.follow_position();
        }
        self.external_torque = self.joint_torque_of_wrench().into();
    }

    /// The first-order position model over one cycle.
    fn follow_position(&mut self) {
        let dt = self.dt();
        let alpha = 1.0 - (-dt / self.config.time_constant_s).exp();
        for i in 0..7 {
            let step = (self.q_cmd[i] - self.q[i]) * alpha;
            self.q[i] += step;
            self.qd[i] = step / dt;
        }
    }

    /// The torque-mode dynamics over one cycle (module docs). If the model
    /// fails (it cannot for finite joint angles) the arm stops.
    fn integrate_dynamics(&mut self) {
        let h = self.dt() / f64::from(self.config.substeps);
        let tau = SVector::from(self.torque);
        for _ in 0..self.config.substeps {
            let Some(qd) = self.dynamics_step(&tau, h) else {
                self.qd = [0.0; 7];
                return;
            };
            let (lo, hi) = (self.config.robot.q_min, self.config.robot.q_max);
            for i in 0..7 {
                self.q[i] += h * qd[i];
                self.qd[i] = qd[i];
                if self.q[i] <= lo[i] || self.q[i] >= hi[i] {
                    self.q[i] = self.q[i].clamp(lo[i], hi[i]);
                    self.qd[i] = 0.0;
                }
            }
        }
    }

    /// `q̇⁺` of one semi-implicit Euler step of length `h`.
    fn dynamics_step(&self, tau: &SVector<f64, 7>, h: f64) -> Option<SVector<f64, 7>> {
        let robot = &self.config.robot;
        let (q, qd) = (SVector::from(self.q), SVector::from(self.qd));
        let m = robot.mass_matrix(&q).ok()?;
        let c = robot.coriolis_torques(&q, &qd).ok()?;
        let ext = self.joint_torque_of_wrench();
        let a = m + SMatrix::<f64, 7, 7>::identity() * (h * self.config.friction);
        let rhs = m * qd + (tau + ext - c) * h;
        ergo_core::math::Cholesky::new(&a).map(|c| c.solve(&rhs))
    }

    /// `Jᵀ w_ext` at the current joint angles.
    fn joint_torque_of_wrench(&self) -> SVector<f64, 7> {
        let w = nalgebra::Vector6::from(self.external.get());
        let j = self.config.robot.jacobian(&SVector::from(self.q));
        j.map(|j| j.transpose() * w).unwrap_or_default()
    }

    /// The measured torque `τ_cmd + g(q) + τ_ext` (module docs).
    fn measured_torque(&self) -> Joints {
        let g = Vector3::new(0.0, 0.0, -STANDARD_GRAVITY);
        let gravity = self
            .config
            .robot
            .gravity_torques(&SVector::from(self.q), &g)
            .unwrap_or_default();
        core::array::from_fn(|i| self.torque[i] + gravity[i] + self.external_torque[i])
    }

    /// The reported external torque: `Jᵀ w_ext` plus the configured noise.
    fn external_torque_estimate(&mut self) -> Joints {
        let a = self.config.external_torque_noise;
        let mut out = self.external_torque;
        if a > 0.0 {
            for x in &mut out {
                *x += self.noise.symmetric(a);
            }
        }
        out
    }

    fn dt(&self) -> f64 {
        f64::from(self.config.send_period_ms) * 1e-3
    }

    fn compute_quality(&self) -> Quality {
        let n = self.answered.len();
        if n < 10 {
            return Quality::Poor;
        }
        let every = f64::from(self.config.receive_multiplier);
        let latencies: Vec<u64> = self.answered.iter().flatten().copied().collect();
        let rate = latencies.len() as f64 * every / n as f64;
        let mean_us = latencies.iter().sum::<u64>() as f64 / latencies.len().max(1) as f64;
        let p_us = f64::from(self.config.send_period_ms) * every * 1e3;
        if rate >= 0.95 && mean_us <= p_us / 2.0 {
            Quality::Excellent
        } else if rate >= 0.7 && mean_us <= p_us {
            Quality::Good
        } else if rate >= 0.4 && mean_us <= 2.0 * p_us {
            Quality::Fair
        } else {
            Quality::Poor
        }
    }

    fn transition(&mut self, k: u64) {
        use SessionState as S;
        let good = self.quality.allows_commanding();
        let overlay = self.config.overlays.get(self.overlay).copied();
        self.state = match self.state {
            S::CommandingWait | S::CommandingActive if self.quality == Quality::Poor => {
                self.report.aborted_overlays += 1;
                self.overlay += 1;
                S::MonitoringWait
            }
            S::CommandingWait | S::CommandingActive if overlay.is_some_and(|o| k >= o.end) => {
                self.overlay += 1;
                S::MonitoringReady
            }
            S::CommandingWait if self.synced >= SYNC_CYCLES => S::CommandingActive,
            S::MonitoringReady if !good => S::MonitoringWait,
            S::MonitoringReady if overlay.is_some_and(|o| k >= o.start && k < o.end) => {
                self.synced = 0;
                self.client_position = None;
                S::CommandingWait
            }
            S::MonitoringWait | S::Idle if good => S::MonitoringReady,
            S::Idle => S::MonitoringWait,
            other => other,
        };
    }

    fn mode(&self) -> ClientCommandMode {
        match (self.state, self.config.overlays.get(self.overlay)) {
            (SessionState::CommandingWait | SessionState::CommandingActive, Some(o)) => o.mode,
            _ => ClientCommandMode::NoCommand,
        }
    }

    fn log(&self, sequence: u32) -> CycleLog {
        CycleLog {
            sequence,
            state: self.state,
            quality: self.quality,
            ipo: self.config.start,
            measured: self.q,
            commanded: self.q_cmd,
            torque: self.torque,
            external_torque: self.external_torque,
            delivered: None,
        }
    }

    fn monitoring(&mut self, sequence: u32) -> std::io::Result<Vec<u8>> {
        let torques = Torques {
            measured: self.measured_torque(),
            external: self.external_torque_estimate(),
        };
        match self.config.wire {
            Wire::Sunrise(v) => self.sunrise(v, sequence, &torques),
            Wire::Krc => self.krc(sequence, &torques),
        }
    }

    fn sunrise(&self, v: Version, sequence: u32, t: &Torques) -> std::io::Result<Vec<u8>> {
        let commanding = matches!(
            self.state,
            SessionState::CommandingWait | SessionState::CommandingActive
        );
        let control = match self.mode() {
            ClientCommandMode::Torque => ControlMode::JointImpedance,
            ClientCommandMode::Wrench => ControlMode::CartesianImpedance,
            _ => ControlMode::Position,
        };
        let overlay = if commanding {
            OverlayType::Joint
        } else {
            OverlayType::NoOverlay
        };
        let since_epoch = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap_or_default();
        let mut m = Monitoring::new(sequence, self.last_client_sequence);
        m.set_connection(
            self.state,
            self.quality,
            self.config.send_period_ms,
            self.config.receive_multiplier,
        )
        .set_robot(
            DriveState::Active,
            SafetyState::NormalOperation,
            OperationMode::Automatic,
            control,
        )
        .set_joint_state(&self.q, &t.measured, &self.torque, &t.external)
        .set_timestamp(since_epoch.as_secs() as u32, since_epoch.subsec_nanos())
        .set_ipo(
            commanding.then_some(&self.config.start),
            self.mode(),
            overlay,
        );
        if v.is_1x() {
            m.set_commanded_joint_position(&self.q_cmd);
        }
        let mut out = vec![0u8; m.buffer_len(v)];
        m.emit(v, &mut out).map_err(std::io::Error::other)?;
        Ok(out)
    }

    fn krc(&self, sequence: u32, t: &Torques) -> std::io::Result<Vec<u8>> {
        let state = match self.state {
            SessionState::CommandingActive => KrcState::Command,
            SessionState::Idle => KrcState::Off,
            _ => KrcState::Monitor,
        };
        let quality = match self.quality {
            Quality::Excellent => KrcQuality::Perfect,
            Quality::Good => KrcQuality::Ok,
            Quality::Fair => KrcQuality::Bad,
            _ => KrcQuality::Unacceptable,
        };
        let to_f32 = |v: &Joints| v.map(|x| x as f32);
        let m = MsrRepr {
            header: krc::Header {
                send_seq: sequence as u16,
                refl_seq: self.last_client_sequence as u16,
            },
            state,
            quality,
            desired_msr_sample_time: self.config.send_period_ms as f32 * 1e-3,
            desired_cmd_sample_time: self.config.send_period_ms as f32 * 1e-3,
            power: 0x7f,
            msr_jnt_pos: to_f32(&self.q),
            cmd_jnt_pos: to_f32(&self.q_cmd),
            msr_jnt_trq: to_f32(&t.measured),
            est_ext_jnt_trq: to_f32(&t.external),
            ..MsrRepr::default()
        };
        let mut out = vec![0u8; krc::MSR_LEN];
        m.emit(&mut out).map_err(std::io::Error::other)?;
        Ok(out)
    }

    /// Applies the faults and queues the datagram (and any held-back one).
    fn inject(&mut self, mut bytes: Vec<u8>, sequence: u32, now: Instant) {
        let f = self.faults();
        if self.rng.chance(f.loss) {
            self.report.faults.lost += 1;
            return;
        }
        let mut intact = true;
        if self.rng.chance(f.corrupt) {
            let at = self.rng.below(bytes.len() as u64) as usize;
            bytes[at] ^= 1 << self.rng.below(8);
            intact = false;
            self.report.faults.corrupted += 1;
        }
        let delay = self.rng.below(f.jitter_us + 1);
        if delay > 0 {
            self.report.faults.delayed += 1;
        }
        let due = now + Duration::from_micros(delay);
        let copies = if self.rng.chance(f.duplicate) {
            self.report.faults.duplicated += 1;
            2
        } else {
            1
        };
        let pending = Pending {
            due,
            bytes,
            sequence,
            intact,
        };
        let previous = self.held_back.take();
        if previous.is_none() && self.rng.chance(f.reorder) {
            self.report.faults.reordered += 1;
            self.held_back = Some(pending);
            return;
        }
        for _ in 1..copies {
            self.outbox.push(Pending {
                bytes: pending.bytes.clone(),
                ..pending
            });
        }
        self.outbox.push(pending);
        if let Some(mut p) = previous {
            p.due = p.due.max(due);
            self.outbox.push(p);
        }
    }

    /// Sends due datagrams until `deadline`, sleeping in between (replies
    /// are collected by the receiver thread, timestamped on arrival).
    fn serve_until(&mut self, deadline: Instant) -> std::io::Result<()> {
        loop {
            self.send_due()?;
            let now = Instant::now();
            if now >= deadline {
                return Ok(());
            }
            let next = self
                .outbox
                .iter()
                .map(|p| p.due)
                .min()
                .unwrap_or(deadline)
                .min(deadline);
            std::thread::sleep(next.saturating_duration_since(now));
        }
    }

    fn send_due(&mut self) -> std::io::Result<()> {
        let now = Instant::now();
        let mut i = 0;
        while i < self.outbox.len() {
            if self.outbox[i].due <= now {
                let p = self.outbox.remove(i);
                self.deliver(&p)?;
            } else {
                i += 1;
            }
        }
        Ok(())
    }

    fn deliver(&mut self, p: &Pending) -> std::io::Result<()> {
        self.socket.send_to(&p.bytes, self.config.client)?;
        let order = self.sent_count;
        self.sent_count += 1;
        if p.intact {
            let first = self.config.first_sequence;
            let k = p.sequence.wrapping_sub(first) as usize;
            if let Some(c) = self.report.cycles.get_mut(k) {
                c.delivered.get_or_insert(order);
            }
        }
        Ok(())
    }

    /// Sends everything still queued (end of run).
    fn flush(&mut self) -> std::io::Result<()> {
        if let Some(p) = self.held_back.take() {
            self.outbox.push(p);
        }
        for p in std::mem::take(&mut self.outbox) {
            self.deliver(&p)?;
        }
        Ok(())
    }

    /// The faults acting in the current cycle.
    fn faults(&self) -> Faults {
        let f = self.config.faults;
        if f.active(self.cycle) {
            f
        } else {
            Faults {
                seed: f.seed,
                ..Faults::default()
            }
        }
    }

    fn reply(&mut self, bytes: &mut [u8], at: Instant) {
        let f = self.faults();
        if self.rng.chance(f.reply_loss) {
            self.report.faults.replies_lost += 1;
            return;
        }
        if !bytes.is_empty() && self.rng.chance(f.reply_corrupt) {
            let at = self.rng.below(bytes.len() as u64) as usize;
            bytes[at] ^= 1 << self.rng.below(8);
            self.report.faults.replies_corrupted += 1;
        }
        let bytes: &[u8] = bytes;
        let decoded = match self.config.wire {
            Wire::Sunrise(v) => Command::parse(v, bytes).map(|c| {
                (
                    c.reflected_sequence_counter(),
                    c.sequence_counter(),
                    c.joint_position(),
                    c.joint_torque(),
                    c.wrench(),
                )
            }),
            Wire::Krc => CmdRepr::parse_bytes(bytes).map(|c| {
                let q = (c.cmd_flags & krc::flags::JNTPOS != 0).then(|| c.jnt_pos.map(f64::from));
                let t =
                    (c.cmd_flags & krc::flags::JNTTRQ != 0).then(|| c.add_jnt_trq.map(f64::from));
                (
                    u32::from(c.header.refl_seq),
                    u32::from(c.header.send_seq),
                    q,
                    t,
                    None,
                )
            }),
        };
        let Ok((reflected, client_sequence, position, torque, wrench)) = decoded else {
            self.report.bad_replies += 1;
            return;
        };
        let reflects = |s: u32| match self.config.wire {
            Wire::Krc => s as u16 == reflected as u16,
            Wire::Sunrise(_) => s == reflected,
        };
        let Some(&(sequence, sent, state)) =
            self.sent_at.iter().rev().find(|(s, _, _)| reflects(*s))
        else {
            self.report.bad_replies += 1;
            return;
        };
        let latency_us = at.saturating_duration_since(sent).as_micros() as u64;
        self.report.replies.push(Reply {
            reflected: sequence,
            client_sequence,
            position,
            torque,
            wrench,
            latency_us,
            state,
        });
        self.last_client_sequence = client_sequence;
        let current = self.sent_at.back().map(|s| s.0);
        if current == Some(sequence) && self.answered_this_cycle.is_none() {
            self.answered_this_cycle = Some(latency_us);
        }
        self.accept(state, position, torque, wrench);
    }

    /// Applies a reply to the session: sync counting in COMMANDING_WAIT, the
    /// command in COMMANDING_ACTIVE.
    fn accept(
        &mut self,
        state: SessionState,
        position: Option<Joints>,
        torque: Option<Joints>,
        wrench: Option<Wrench>,
    ) {
        let needs_extra = match self.mode() {
            ClientCommandMode::Torque => torque.is_some(),
            ClientCommandMode::Wrench => wrench.is_some(),
            _ => true,
        };
        match (self.state, state) {
            (SessionState::CommandingWait, SessionState::CommandingWait) => {
                let mirrors = position.is_some_and(|q| {
                    q.iter()
                        .zip(&self.config.start)
                        .all(|(a, b)| (a - b).abs() < MIRROR_TOLERANCE)
                });
                self.synced = if mirrors && needs_extra {
                    self.synced + 1
                } else {
                    0
                };
            }
            (SessionState::CommandingActive, SessionState::CommandingActive) if needs_extra => {
                if let Some(q) = position.filter(|q| q.iter().all(|x| x.is_finite())) {
                    self.client_position = Some(q);
                }
                self.client_torque = torque.unwrap_or([0.0; 7]);
            }
            _ => {}
        }
    }
}
