//! The station: what runs on the robot's controller — the three device
//! sessions (FRI, MVN, CANopen) around the control cycle
//! ([`ergo_cell::Cell`]). It does no I/O of its own: its sockets and CAN
//! port are whatever transports the caller gives it (real UDP and CAN, or
//! the simulators' in-process ones in virtual time), and time comes in as
//! [`Instant`]s.
//!
//! Per FRI message that must be answered ([`Station::serve`]): one cycle of
//! the hand master, the latest body state of both sides from the MVN
//! session, the cell's step, and the reply — the cell's torques, or a hold.

use std::error::Error;

use ergo_cell::{BodyInput, Cell, CellConfig, Command, Inputs, Instant, Link, Output, RobotInput};
use ergo_core::body::Side;
use ergo_core::body::presets::sagittal;
use ergo_core::robot::task::{Grip, GripState, Phase, State, Step};
use ergo_fri::{
    Answer, Client, CommandMode, Config, Event, HoldReason, Joints, Received, Session,
    SessionState, Setpoint, Ticket, Version,
};
use ergo_hal_sim::lbr::Report;
use ergo_mvn::body_mapping::SagittalPair;
use ergo_mvn::session::SessionConfig;
use ergo_softhand::{Command as HandCommand, Driver, GraspState, Phase as HandPhase, Status};
use ergo_udp::Udp;
use nalgebra::{SVector, Vector3};

use crate::outcome::{Cost, Links, Log, Sample, round_trips};

/// The MVN session of the station: both sagittal sides, datagrams
/// reassembled in a heap buffer as large as the largest datagram.
type Mvn = ergo_mvn::session::Session<f64, SagittalPair<f64>, Vec<u8>>;

/// Largest MVN datagram (the u16 payload size plus the header).
const MVN_DATAGRAM: usize = 65_535 + ergo_mvn::HEADER_LEN;
/// MVN datagrams taken from the socket per call of [`Station::listen`].
const MVN_DRAIN: usize = 256;
/// Closure command for the part (ticks).
const GRASP: i32 = 19_000;
/// The task at home, waiting for a tool.
const HOME_WAITING: State = State {
    phase: Phase::Homing,
    step: Step::Waiting,
};
/// Samples logged for the figure, every this many cycles.
const LOG_EVERY: usize = 10;

/// What an FRI message asks of the station.
#[derive(Clone, Copy, Debug)]
pub enum Heard {
    /// Nothing arrived.
    Nothing,
    /// Only foreign or undecodable datagrams arrived.
    Ignored,
    /// A message that needs no answer, in this session state.
    Silent(SessionState),
    /// A message to answer.
    Due(Due),
}

/// The parts of a due FRI message the cycle needs.
#[derive(Clone, Copy, Debug)]
pub struct Due {
    ticket: Ticket,
    link: ergo_fri::Link,
    q: Joints,
    tau_ext: Joints,
}

impl Heard {
    /// What `received` asks (copied out, so the client is free again).
    pub fn of(received: &Received<'_>) -> Self {
        match received {
            Received::Event(Event::Due(d)) => Heard::Due(Due {
                ticket: d.ticket,
                link: d.link,
                q: d.monitoring
                    .measured_joint_position()
                    .unwrap_or([f64::NAN; 7]),
                tau_ext: d.monitoring.external_torque().unwrap_or([f64::NAN; 7]),
            }),
            Received::Event(Event::Silent { state, .. }) => Heard::Silent(*state),
            Received::Foreign | Received::Rejected(_) => Heard::Ignored,
            Received::Nothing => Heard::Nothing,
        }
    }
}

/// The FRI link as the cycle sees it: only a quality hold degrades it (the
/// session's other holds last one message and the cycle goes on).
fn cell_link(link: ergo_fri::Link) -> Link {
    match link {
        ergo_fri::Link::Commanding => Link::Commanding,
        ergo_fri::Link::Degraded(HoldReason::Quality) => Link::Degraded,
        ergo_fri::Link::Degraded(_) => Link::Commanding,
        ergo_fri::Link::NotCommanding => Link::Monitoring,
    }
}

/// The gripper's state for the task, from the hand master's.
fn grip_state(s: &Status) -> GripState {
    match s.grasp {
        GraspState::Open => GripState::Open,
        GraspState::Holding => GripState::Holding,
        GraspState::Fault | GraspState::Slipped => GripState::Fault,
        GraspState::Opening | GraspState::Closing | GraspState::Closed => GripState::Moving,
    }
}

/// The FRI session the station runs: FRI 2.7, joint positions plus torques
/// (the joint impedance mode with zero gains, as kim2019 drove the arm).
pub fn fri_session() -> Result<Session, Box<dyn Error>> {
    Ok(Session::new(Config::lbr_iiwa_14(
        Version::V2_7,
        CommandMode::JointPositionTorque,
    ))?)
}

/// The station: device sessions and the cycle, over the transports `F`
/// (FRI), `M` (MVN) and `C` (CAN).
#[derive(Debug)]
pub struct Station<F: Udp, M: Udp, C> {
    fri: Client<F>,
    mvn_socket: M,
    mvn: Mvn,
    hand: Driver<C>,
    hand_command: HandCommand,
    cell: Cell<f64>,
    buffer: Vec<u8>,
    /// What happened so far.
    pub log: Log,
}

impl<F: Udp, M: Udp, C: embedded_can::nb::Can> Station<F, M, C> {
    /// A station for `config`, the robot at rest at `q0`, over the FRI
    /// client, the socket the suit streams to, and the hand driver.
    pub fn new(
        config: &CellConfig<f64>,
        q0: &SVector<f64, 7>,
        fri: Client<F>,
        mvn_socket: M,
        hand: Driver<C>,
    ) -> Result<Self, Box<dyn Error>> {
        let left = sagittal::model(&config.subject, Side::Left)?;
        let right = sagittal::model(&config.subject, Side::Right)?;
        let mapping = SagittalPair::new(&left, &right)?;
        let mvn_config = SessionConfig {
            character: config.character,
            ..SessionConfig::default()
        };
        Ok(Self {
            fri,
            mvn_socket,
            mvn: Mvn::new(mvn_config, mapping, vec![0; MVN_DATAGRAM]),
            hand,
            hand_command: HandCommand::Open,
            cell: Cell::new(config, q0)?,
            buffer: vec![0; MVN_DATAGRAM],
            log: Log::default(),
        })
    }

    /// The FRI client, to receive or wait with.
    pub fn fri(&mut self) -> &mut Client<F> {
        &mut self.fri
    }

    /// The MVN socket.
    pub fn mvn_socket(&mut self) -> &mut M {
        &mut self.mvn_socket
    }

    /// The links' counters at the end of a run whose simulated controller
    /// reported `lbr`.
    pub fn links(&self, lbr: &Report) -> Links {
        Links {
            fri: *self.fri.counters(),
            fri_round_trip_us: round_trips(lbr),
            fri_aborted: lbr.aborted_overlays,
            mvn: self.mvn.stats(),
            can: *self.hand.master().counters(),
            hand_resets: self.log.hand_resets,
        }
    }

    /// Hands every datagram waiting at the MVN socket to the session,
    /// stamped `now` (at most `MVN_DRAIN`, 256).
    pub fn listen(&mut self, now: Instant) -> Result<(), Box<dyn Error>> {
        for _ in 0..MVN_DRAIN {
            let got = self
                .mvn_socket
                .try_recv(&mut self.buffer)
                .map_err(|e| format!("MVN socket: {e:?}"))?;
            let Some((n, from)) = got else {
                break;
            };
            let datagram = self.buffer.get(..n).unwrap_or_default();
            let _ = self.mvn.handle(datagram, Some(from.ip()), now);
        }
        Ok(())
    }

    /// One cycle for the due FRI message `due`, received at `now`, with the
    /// tool recognised in `tool`'s hand: the hand master's cycle, the
    /// cell's step, the reply.
    pub fn serve(
        &mut self,
        now: Instant,
        tool: Option<Side>,
        due: Due,
    ) -> Result<Output<f64>, Box<dyn Error>> {
        let status = self.hand.cycle(now.total_micros(), self.hand_command);
        // A hand in its safe state is re-initialised once the robot is home
        // and empty (the task's reaction to a hand fault without a part).
        if status.phase == HandPhase::Stopped && self.cell.state() == HOME_WAITING {
            self.hand.master_mut().reset(now.total_micros());
            self.log.hand_resets += 1;
        }
        let inputs = Inputs {
            now,
            robot: RobotInput {
                q: SVector::from(due.q),
                tau_ext: SVector::from(due.tau_ext),
                link: cell_link(due.link),
            },
            body: self.body(),
            grip: grip_state(&status),
            tool,
        };
        let started = std::time::Instant::now();
        let out = self.cell.step(&inputs, &mut ());
        let seconds = started.elapsed().as_secs_f64();
        let answer = match out.command {
            Command::Torque(torque) => Answer::Command(Setpoint {
                joint_position: due.q,
                torque: torque.into(),
                ..Setpoint::default()
            }),
            Command::Hold(_) => Answer::Hold,
        };
        // The session counts what it sent; the cycle's output says why.
        let _sent = self
            .fri
            .reply(due.ticket, answer)
            .map_err(|e| format!("FRI reply: {e:?}"))?;
        self.hand_command = match out.grip {
            Grip::Close => HandCommand::Close(GRASP),
            Grip::Open => HandCommand::Open,
            Grip::Keep => self.hand_command,
        };
        self.record(&inputs, &out, seconds);
        Ok(out)
    }

    /// The latest body state of both sides, as the cycle takes it.
    fn body(&self) -> Option<BodyInput<f64>> {
        self.mvn.latest().map(|s| BodyInput {
            character: s.character,
            received: s.received,
            sides: s.posture.map(Some),
        })
    }

    fn record(&mut self, inputs: &Inputs<f64>, out: &Output<f64>, seconds: f64) {
        let log = &mut self.log;
        let d = &out.diagnostics;
        log.costs.push(Cost {
            seconds,
            optimised: d.iterations > 0,
        });
        log.transitions.extend(out.transition);
        log.plans.extend(out.plan);
        if log.inputs.len().is_multiple_of(LOG_EVERY) {
            let pelvis = inputs
                .body
                .and_then(|b| b.sides.into_iter().flatten().next())
                .map_or_else(Vector3::zeros, |p| p.position);
            let base = self.cell.config().geometry.robot_base;
            log.samples.push(Sample {
                time: inputs.now.secs_f64(),
                state: d.state,
                overloading: d.overloading,
                pelvis,
                tcp: (base * d.tcp).translation.vector,
            });
        }
        log.inputs.push(*inputs);
    }
}
