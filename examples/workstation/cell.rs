//! The cell: the simulated LBR (FRI 2.7 over UDP), the simulated suit
//! (MVN over UDP) worn by the simulated worker, and the simulated SoftHand
//! (CANopen on the in-process bus), wired to the controller through the
//! real adapters. [`run`] plays one [`Scenario`] in real time.

use std::net::UdpSocket;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use ergo_core::body::Side;
use ergo_core::body::presets::sagittal;
use ergo_core::robot::iiwa::{Iiwa14, IkSettings};
use ergo_core::robot::task::{GripState, RobotLink, State, Transition};
use ergo_fri::udp::StdSocket;
use ergo_fri::{
    Action, Client, ClientCommandMode, CommandMode, Config, Counters, Cycle, HoldReason,
    Monitoring, Session, SessionState, Setpoint, Version,
};
use ergo_hal_sim::faults::{Faults, Window};
use ergo_hal_sim::hand::{Bus, HandParams, Object, RealTime, SimHand};
use ergo_hal_sim::lbr::{LbrConfig, LbrSim, Overlay, Report, Wire};
use ergo_hal_sim::suit::{Character, Streamer, Suit, SuitConfig};
use ergo_hal_sim::worker::{self, SharedWorker, Worker, WorkerConfig, WorkerEvent};
use ergo_mvn::body_mapping::SagittalPair;
use ergo_mvn::receiver::Receiver;
use ergo_mvn::session::{SessionConfig, SessionStats, StateOf};
use ergo_softhand::{
    Command as HandCommand, Driver, GraspState, HandConfig, Master, Phase as HandPhase,
};
use nalgebra::{SVector, Vector3};

use crate::controller::{Body, Controller, Cost, J, Measured, Plan, R};
use crate::scenario::{Scenario, WORKER_START, WORKER_STEP, poses, robot_base};

/// FRI send period (ms): kim2019 commanded at 500 Hz.
pub const PERIOD_MS: u32 = 2;
/// Suit sample rate (Hz).
const SUIT_HZ: f64 = 120.0;
/// Body data older than this is stale (s).
const BODY_MAX_AGE: ergo_core::time::Duration = ergo_core::time::Duration::from_millis(100);
/// The hand's heartbeat timeout and watchdog, and (half of it) the longest
/// gap in its feedback (ms). The cell runs the hand master in its 500 Hz
/// loop on a shared desktop machine, where the loop can stall for tens of
/// milliseconds; a real controller would keep the defaults (50 ms, 5 cycles).
const HAND_TIMEOUT_MS: u16 = 250;
/// Closure command for the part (ticks).
const GRASP: i32 = 19_000;
/// The task at home, waiting for a tool.
const HOME_WAITING: State = State {
    phase: ergo_core::robot::task::Phase::Homing,
    step: ergo_core::robot::task::Step::Waiting,
};
/// Samples logged for the figure, every this many cycles.
const LOG_EVERY: u64 = 10;

/// One logged instant, for the figure.
#[derive(Clone, Copy, Debug)]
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

/// The link statistics of a run.
#[derive(Clone, Copy, Debug)]
pub struct Links {
    /// FRI client counters.
    pub fri: Counters,
    /// FRI replies the controller logged, and their median and largest round trip (µs).
    pub fri_round_trip_us: (usize, u64, u64),
    /// Overlays the controller aborted (quality POOR).
    pub fri_aborted: u64,
    /// MVN receiver counters.
    pub mvn: SessionStats,
    /// SoftHand master counters.
    pub can: ergo_softhand::Counters,
    /// Times the hand was re-initialised after a fault.
    pub hand_resets: u32,
}

/// What a run produced.
#[derive(Debug)]
pub struct Outcome {
    /// State changes.
    pub transitions: Vec<Transition<f64>>,
    /// The optimisations.
    pub plans: Vec<Plan>,
    /// Optimisations that found no feasible posture.
    pub failed_optimisations: usize,
    /// ΔΓ measured once the worker settled at each optimised target: (plan index, ΔΓ).
    pub settled: Vec<(usize, SVector<f64, J>)>,
    /// The log for the figure.
    pub samples: Vec<Sample>,
    /// Controller cost per cycle, live (sharing the process with the
    /// simulators' threads).
    pub costs: Vec<Cost>,
    /// Controller cost per cycle when the run's inputs are replayed through
    /// a fresh controller on its own (same decisions, nothing else running).
    pub replayed: Vec<Cost>,
    /// Link statistics.
    pub links: Links,
    /// The simulated controller's log.
    pub lbr: Report,
}

/// The body state of both sides, as the MVN session publishes it.
type BothSides = StateOf<f64, SagittalPair<f64>>;

/// The MVN receiver in its own thread, publishing the latest body state of
/// both sides; the controller picks the side of the hand it serves.
struct BodyFeed {
    latest: Arc<Mutex<Option<BothSides>>>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<SessionStats>>,
}

impl BodyFeed {
    fn start(
        scenario: &Scenario,
        epoch: Instant,
    ) -> Result<(Self, std::net::SocketAddr), Box<dyn std::error::Error>> {
        let socket = UdpSocket::bind("127.0.0.1:0")?;
        let addr = socket.local_addr()?;
        let left = sagittal::model(&scenario.anthropometry, Side::Left)?;
        let right = sagittal::model(&scenario.anthropometry, Side::Right)?;
        let mapping = SagittalPair::new(&left, &right)?;
        let mut receiver = Receiver::with_socket(socket, SessionConfig::default(), mapping, epoch);
        let latest = Arc::new(Mutex::new(None));
        let stop = Arc::new(AtomicBool::new(false));
        let (l, st) = (Arc::clone(&latest), Arc::clone(&stop));
        let thread = std::thread::spawn(move || {
            while !st.load(Ordering::Relaxed) {
                if let Ok(Some(_)) = receiver.poll(Duration::from_millis(5)) {
                    *l.lock().unwrap_or_else(PoisonError::into_inner) =
                        receiver.session().latest().copied();
                }
            }
            receiver.session().stats()
        });
        Ok((
            Self {
                latest,
                stop,
                thread: Some(thread),
            },
            addr,
        ))
    }

    fn body(&self, epoch: Instant, side: Side) -> Option<Body> {
        let since = epoch.elapsed().as_micros();
        let now = ergo_core::time::Instant::from_micros(u64::try_from(since).unwrap_or(u64::MAX));
        let latest = *self.latest.lock().unwrap_or_else(PoisonError::into_inner);
        latest.map(|b| Body {
            posture: *b.posture_of(side),
            time: b.received.secs_f64(),
            fresh: b.age(now) <= BODY_MAX_AGE,
        })
    }

    fn stop(mut self) -> SessionStats {
        self.stop.store(true, Ordering::Relaxed);
        self.thread
            .take()
            .and_then(|t| t.join().ok())
            .unwrap_or_default()
    }
}

fn grip_state(s: &ergo_softhand::Status) -> GripState {
    match s.grasp {
        GraspState::Open => GripState::Open,
        GraspState::Holding => GripState::Holding,
        GraspState::Fault | GraspState::Slipped => GripState::Fault,
        GraspState::Opening | GraspState::Closing | GraspState::Closed => GripState::Moving,
    }
}

fn worker_config(scenario: &Scenario) -> WorkerConfig {
    let t = &scenario.timeline;
    let mut c = WorkerConfig::default_for(scenario.anthropometry, WORKER_START);
    c.tool_mass = scenario.tool_mass;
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

fn start_suit(
    scenario: &Scenario,
    worker: &SharedWorker,
    target: std::net::SocketAddr,
) -> Result<Streamer, Box<dyn std::error::Error>> {
    let suit = Suit::new(SuitConfig {
        rate_hz: SUIT_HZ,
        characters: vec![Character {
            id: 0,
            name: format!("subject {}", scenario.subject),
            anthropometry: scenario.anthropometry,
            script: worker::script(Arc::clone(worker)),
            props: 0,
            fingers: false,
        }],
        split_items: None,
        meta_every: 120,
        start_of_day_ms: 0,
    })?;
    let faults = Faults {
        stall: scenario
            .faults
            .suit_stall
            .map(|w| Window::from_secs_f64(w.from, w.to)),
        ..Faults::default()
    };
    Ok(Streamer::start(suit, faults, target)?)
}

/// The robot's joint posture at the home pose.
fn home_joints(robot: &Iiwa14<f64>) -> Result<SVector<f64, R>, ergo_core::Error> {
    let seed = SVector::from([0.0, 0.6, 0.0, -1.4, 0.0, 0.9, 0.0]);
    let ik = robot.inverse_kinematics(&poses().home, &seed, &IkSettings::default())?;
    Ok(ik.q)
}

fn start_lbr(
    scenario: &Scenario,
    q0: &SVector<f64, R>,
    client: std::net::SocketAddr,
) -> std::io::Result<LbrSim> {
    let dt = f64::from(PERIOD_MS) * 1e-3;
    let cycles = (scenario.timeline.end / dt).round() as u64;
    let mut config = LbrConfig::new(Wire::Sunrise(Version::V2_7), cycles);
    config.send_period_ms = PERIOD_MS;
    config.start = (*q0).into();
    config.overlays = vec![Overlay {
        start: 20,
        end: cycles,
        mode: ClientCommandMode::Torque,
    }];
    if let Some((w, p)) = scenario.faults.fri_loss {
        config.reply_faults.window = Some(Window::from_secs_f64(w.from, w.to));
        config.reply_faults.loss = p;
    }
    LbrSim::spawn(config, client)
}

/// Plays `scenario` in real time and returns what happened.
pub fn run(scenario: &Scenario) -> Result<Outcome, Box<dyn std::error::Error>> {
    let robot = Iiwa14::new();
    let q0 = home_joints(&robot)?;
    let worker: SharedWorker = Arc::new(Mutex::new(Worker::new(worker_config(scenario))?));
    let epoch = Instant::now();
    let (feed, feed_addr) = BodyFeed::start(scenario, epoch)?;
    let streamer = start_suit(scenario, &worker, feed_addr)?;

    let bus = Bus::new();
    let mut hand = SimHand::new(bus.port(), HandParams::default());
    hand.set_object(Some(Object {
        contact: 9000.0,
        stiffness: 0.5,
    }));
    let hand = RealTime::start(hand);
    let hand_config = HandConfig {
        cycle_us: PERIOD_MS * 1000,
        heartbeat_timeout_ms: HAND_TIMEOUT_MS,
        hand_watchdog_ms: HAND_TIMEOUT_MS,
        max_missed_feedback: (u32::from(HAND_TIMEOUT_MS) / (2 * PERIOD_MS)) as u8,
        ..HandConfig::default()
    };
    let mut driver = Driver::new(bus.port(), Master::new(hand_config)?);
    let mut hand_resets = 0;

    let socket = UdpSocket::bind("127.0.0.1:0")?;
    let sim = start_lbr(scenario, &q0, socket.local_addr()?)?;
    let force = sim.external_force();
    let mut client = Client::new(
        StdSocket::from_std(socket),
        sim.addr(),
        Session::new(Config::lbr_iiwa_14(
            Version::V2_7,
            CommandMode::JointPositionTorque,
        ))?,
    );

    let mut controller = Controller::new(scenario, &q0)?;
    let mut log = Log::default();
    let mut hand_command = HandCommand::Open;
    let mut was_active = false;
    let mut cycle = 0u64;
    loop {
        let time = epoch.elapsed().as_secs_f64();
        let now_us = (time * 1e6) as u64;
        let status = driver.cycle(now_us, hand_command);
        let grip = grip_state(&status);
        // A hand in its safe state is re-initialised once the robot is home
        // and empty (the task's reaction to a hand fault without a part).
        if status.phase == HandPhase::Stopped && controller.state() == HOME_WAITING {
            driver.master_mut().reset(now_us);
            hand_resets += 1;
        }
        let tool = lock(&worker).tool().map(|(_, side)| side);
        let body = feed.body(epoch, tool.unwrap_or(controller.hand()));
        let mut answered = None;
        let inputs = &mut log.inputs;
        let mut app = |m: &Monitoring| {
            let measured = measured(m, time, RobotLink::Commanding, grip, tool);
            inputs.push((measured, body));
            let command = controller.cycle(&measured, body.as_ref());
            let torque = command.as_ref().ok().and_then(|c| c.torque);
            answered = Some(command);
            Setpoint {
                joint_position: m.measured_joint_position().unwrap_or_default(),
                torque: torque.map_or([f64::NAN; 7], Into::into),
                ..Setpoint::default()
            }
        };
        let outcome = match client.cycle(Duration::from_millis(500), &mut app)? {
            Cycle::Timeout => break,
            Cycle::Handled(o) => o,
            Cycle::Foreign | Cycle::Rejected(_) => continue,
        };
        if outcome.state == SessionState::Idle {
            break;
        }
        let active = outcome.state == SessionState::CommandingActive;
        was_active |= active;
        let command = match answered {
            Some(c) => Some(c?),
            None if was_active => {
                let link = match (active, outcome.action) {
                    (true, Action::Hold(HoldReason::Quality)) => RobotLink::Degraded,
                    (true, _) => RobotLink::Commanding,
                    (false, _) => RobotLink::Lost,
                };
                let m = client.session().last_message();
                let m = m.map(|m| measured(m, time, link, grip, tool));
                log.inputs.extend(m.map(|m| (m, body)));
                m.map(|m| controller.cycle(&m, body.as_ref())).transpose()?
            }
            None => None,
        };
        if let Some(c) = command {
            hand_command = match c.grip {
                ergo_core::robot::task::Grip::Close => HandCommand::Close(GRASP),
                ergo_core::robot::task::Grip::Open => HandCommand::Open,
                ergo_core::robot::task::Grip::Keep => hand_command,
            };
            log.transitions.extend(c.transition);
        }
        step_world(&worker, &controller, &force, time);
        if cycle.is_multiple_of(LOG_EVERY) {
            log.sample(&controller, body.as_ref(), time);
        }
        cycle += 1;
    }
    sim.stop();
    let lbr = sim.join()?;
    streamer.stop()?;
    drop(hand);
    let mvn = feed.stop();
    let mut latencies = lbr.latencies_us();
    latencies.sort_unstable();
    let links = Links {
        fri: *client.counters(),
        fri_round_trip_us: (
            latencies.len(),
            latencies.get(latencies.len() / 2).copied().unwrap_or(0),
            latencies.last().copied().unwrap_or(0),
        ),
        fri_aborted: lbr.aborted_overlays,
        mvn,
        can: *driver.master().counters(),
        hand_resets,
    };
    let replayed = replay(scenario, &q0, &log.inputs)?;
    Ok(Outcome {
        replayed,
        settled: settled(&log, &controller.plans),
        transitions: log.transitions,
        failed_optimisations: controller.failed,
        plans: controller.plans,
        samples: log.samples,
        costs: controller.costs,
        links,
        lbr,
    })
}

/// The run's controller inputs through a fresh controller, for its cost alone.
fn replay(
    scenario: &Scenario,
    q0: &SVector<f64, R>,
    inputs: &[(Measured, Option<Body>)],
) -> Result<Vec<Cost>, ergo_core::Error> {
    let mut c = Controller::new(scenario, q0)?;
    for (m, body) in inputs {
        c.cycle(m, body.as_ref())?;
    }
    Ok(c.costs)
}

fn lock(worker: &SharedWorker) -> std::sync::MutexGuard<'_, Worker> {
    worker.lock().unwrap_or_else(PoisonError::into_inner)
}

fn measured(
    m: &Monitoring,
    time: f64,
    link: RobotLink,
    grip: GripState,
    tool: Option<Side>,
) -> Measured {
    Measured {
        time,
        q: SVector::from(m.measured_joint_position().unwrap_or_default()),
        tau_ext: SVector::from(m.external_torque().unwrap_or_default()),
        link,
        grip,
        tool,
    }
}

/// The world between two cycles: the worker follows the part (held by the
/// robot) and watches the guide, and pushes on its script.
fn step_world(
    worker: &SharedWorker,
    controller: &Controller,
    force: &ergo_hal_sim::lbr::ExternalForce,
    time: f64,
) {
    let base = robot_base();
    let tcp_world = (base * controller.tcp).translation.vector;
    let mut w = lock(worker);
    let carrying = controller.carrying();
    w.set_hand_target(carrying.then_some(tcp_world));
    w.set_guide(controller.guide().map(|(_, q)| q));
    let _ = w.step(time, f64::from(PERIOD_MS) * 1e-3);
    let push = w.push_force(time).filter(|_| carrying);
    let f = base
        .rotation
        .inverse_transform_vector(&push.unwrap_or_else(Vector3::zeros));
    force.set([f.x, f.y, f.z, 0.0, 0.0, 0.0]);
}

#[derive(Default)]
struct Log {
    transitions: Vec<Transition<f64>>,
    samples: Vec<Sample>,
    inputs: Vec<(Measured, Option<Body>)>,
}

impl Log {
    fn sample(&mut self, c: &Controller, body: Option<&Body>, time: f64) {
        let tcp = (robot_base() * c.tcp).translation.vector;
        self.samples.push(Sample {
            time,
            state: c.state(),
            overloading: body.filter(|b| b.fresh).and(c.overloading),
            pelvis: body.map_or_else(Vector3::zeros, |b| b.posture.position),
            tcp,
        });
    }
}

/// ΔΓ once the worker settled at each optimised target: the mean over the
/// last second of each `Holding` stretch that follows the plan.
fn settled(log: &Log, plans: &[Plan]) -> Vec<(usize, SVector<f64, J>)> {
    use ergo_core::robot::task::{Phase, Step};
    let holding =
        |s: &Sample| s.state.phase == Phase::CoManipulation && s.state.step == Step::Holding;
    let mut out = Vec::new();
    let mut i = 0;
    while i < log.samples.len() {
        if !holding(&log.samples[i]) {
            i += 1;
            continue;
        }
        let start = i;
        while i < log.samples.len() && holding(&log.samples[i]) {
            i += 1;
        }
        let end_time = log.samples[i - 1].time;
        let window: Vec<_> = log.samples[start..i]
            .iter()
            .filter(|s| s.time >= end_time - 1.0)
            .filter_map(|s| s.overloading)
            .collect();
        let t0 = log.samples[start].time;
        let plan = plans.iter().rposition(|p| p.time <= t0);
        if let (Some(p), false) = (plan, window.is_empty()) {
            let mean = window.iter().sum::<SVector<f64, J>>() / window.len() as f64;
            out.push((p, mean));
        }
    }
    out
}
