//! The simulated controller as a sans-IO core, stepped by the caller in its
//! own time: [`Lbr::poll`] runs the cycles as they come due and hands out
//! the monitoring datagrams, [`Lbr::receive`] takes the client's replies.

use ergo_core::time::{Duration, Instant};

use super::config::{ConfigError, IDLE_CYCLES, LbrConfig};
use super::dynamics::Arm;
use super::report::{CycleLog, Report};
use super::session::Session;
use super::wire::{self, Message};
use crate::link::Link;
use crate::rng::Rng;

/// Stream of the faults' seed for the external torque noise.
const NOISE_STREAM: u64 = 2;

/// The simulated LBR controller, stepped in the caller's time (module docs
/// of [`super`]).
///
/// Cycle `k` is due at `k · sendPeriod` after [`Instant::ZERO`]; a cycle
/// polled more than a period late is run at once and the schedule slips
/// from there (no burst). The monitoring datagrams pass through a
/// [`Link`] with [`LbrConfig::faults`], the replies through one with
/// [`LbrConfig::reply_faults`]; the reply latency is measured from the
/// cycle that sent the reflected message to the reply's arrival, both in
/// the caller's time.
///
/// ```
/// use ergo_core::time::Duration;
/// use ergo_fri::{Config, CommandMode, Session, SessionState, Setpoint, Version};
/// use ergo_hal_sim::lbr::{Lbr, LbrConfig, Wire};
///
/// // 50 cycles against ergo-fri's session answering 200 µs later: the
/// // quality becomes good and the session READY, then IDLE closes it.
/// let mut lbr = Lbr::new(LbrConfig::new(Wire::Sunrise(Version::V2_7), 50))?;
/// let mut session = Session::new(Config::lbr_iiwa_14(Version::V2_7, CommandMode::JointPosition))
///     .expect("config");
/// let mut out = [0u8; ergo_fri::frame::MAX_DATAGRAM_LEN];
/// let mut app = |_: &ergo_fri::Monitoring| Setpoint::default();
/// while let Some(t) = lbr.next_due() {
///     while let Some(datagram) = lbr.poll(t) {
///         let outcome = session.handle(&datagram, &mut out, &mut app).expect("decodes");
///         if outcome.len > 0 {
///             lbr.receive(t + Duration::from_micros(200), &out[..outcome.len]);
///         }
///     }
/// }
/// let report = lbr.into_report();
/// assert_eq!(report.cycles.len(), 53);
/// assert_eq!(
///     report.state_sequence(),
///     [SessionState::MonitoringWait, SessionState::MonitoringReady, SessionState::Idle]
/// );
/// assert_eq!(report.replies.len(), 50);
/// # Ok::<(), ergo_hal_sim::lbr::ConfigError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Lbr {
    config: LbrConfig,
    session: Session,
    arm: Arm,
    downlink: Link,
    uplink: Link,
    noise: Rng,
    report: Report,
    /// The next cycle to run.
    cycle: u64,
    /// When it is due.
    due: Instant,
    /// Datagrams handed out so far.
    handed_out: u64,
}

impl Lbr {
    /// A controller at the start of `config`'s run, cycle 0 due at
    /// [`Instant::ZERO`].
    ///
    /// # Errors
    /// The first setting of `config` out of its range.
    pub fn new(config: LbrConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self {
            session: Session::new(),
            arm: Arm::new(config.start),
            downlink: Link::new(config.faults),
            uplink: Link::new(config.reply_faults),
            noise: Rng::stream(config.faults.seed, NOISE_STREAM),
            report: Report::default(),
            cycle: 0,
            due: Instant::ZERO,
            handed_out: 0,
            config,
        })
    }

    /// The run's settings.
    #[must_use]
    pub fn config(&self) -> &LbrConfig {
        &self.config
    }

    /// The external wrench `[fx, fy, fz, mx, my, mz]` at the TCP, base-frame
    /// axes (N, N·m), from the next cycle on; a non-finite wrench acts as
    /// zero.
    pub fn set_external_force(&mut self, wrench: [f64; 6]) {
        self.arm.wrench = if wrench.iter().all(|x| x.is_finite()) {
            wrench
        } else {
            [0.0; 6]
        };
    }

    fn cycles_total(&self) -> u64 {
        self.config.cycles + IDLE_CYCLES
    }

    fn period(&self) -> Duration {
        Duration::from_millis(u64::from(self.config.send_period_ms))
    }

    /// When something is next due: a cycle, a delayed datagram, a delayed
    /// reply; `None` once [`finished`](Self::finished).
    #[must_use]
    pub fn next_due(&self) -> Option<Instant> {
        if self.finished() {
            return None;
        }
        let cycle = (self.cycle < self.cycles_total()).then_some(self.due);
        [cycle, self.downlink.next_due(), self.uplink.next_due()]
            .into_iter()
            .flatten()
            .min()
    }

    /// Whether every cycle, the closing IDLE ones included, has run and
    /// every datagram has been handed out.
    #[must_use]
    pub fn finished(&self) -> bool {
        self.cycle >= self.cycles_total() && self.downlink.is_empty()
    }

    /// The next monitoring datagram due by `now` for the client: first the
    /// replies due by then are applied, then the cycle due by then (if any)
    /// runs — session state, quality, joint model — and sends its message
    /// into the link. `None` if nothing is due (call again at
    /// [`next_due`](Self::next_due)); call until `None`, a faulty link can
    /// have several datagrams due at once.
    pub fn poll(&mut self, now: Instant) -> Option<Vec<u8>> {
        self.apply_replies(now);
        if self.cycle < self.cycles_total() && now >= self.due {
            self.run_cycle(now);
        }
        let d = self.downlink.recv_delivery(now);
        if let Some(d) = &d {
            if let Some(c) = self
                .report
                .cycles
                .get_mut(d.index as usize)
                .filter(|_| d.intact)
            {
                c.delivered.get_or_insert(self.handed_out);
            }
            self.handed_out += 1;
        }
        self.report.faults = *self.downlink.counts();
        d.map(|d| d.unit)
    }

    /// A reply from the client arriving at `now`; it passes the reply link
    /// and is applied once due (at once without delay faults).
    pub fn receive(&mut self, now: Instant, reply: &[u8]) {
        self.uplink.send(now, reply.to_vec());
        self.apply_replies(now);
    }

    /// What happened so far.
    #[must_use]
    pub fn report(&self) -> &Report {
        &self.report
    }

    /// What happened, at the end of the run.
    #[must_use]
    pub fn into_report(self) -> Report {
        self.report
    }

    fn apply_replies(&mut self, now: Instant) {
        while let Some(d) = self.uplink.recv_delivery(now) {
            let reply = wire::reply(self.config.wire, &d.unit)
                .and_then(|r| self.session.reply(&self.config, &r, d.due));
            match reply {
                Some(r) => self.report.replies.push(r),
                None => self.report.bad_replies += 1,
            }
        }
        self.report.reply_faults = *self.uplink.counts();
    }

    /// Cycle `self.cycle` at `now`.
    fn run_cycle(&mut self, now: Instant) {
        let c = &self.config;
        let k = self.cycle;
        if self.session.advance(c, k) {
            self.report.aborted_overlays += 1;
        }
        let s = &self.session;
        let target = match (s.state, s.client_position) {
            (ergo_fri::SessionState::CommandingActive, Some(q)) => q,
            _ => c.start,
        };
        self.arm
            .cycle(c, &target, &s.client_torque, s.torque_control(c));
        let sequence = c.first_sequence.wrapping_add(k as u32);
        let mut measured = self.arm.q;
        self.downlink.values(now, &mut measured);
        let mut external_torque = self.arm.external_torque;
        if c.external_torque_noise > 0.0 {
            for x in &mut external_torque {
                *x += self.noise.symmetric(c.external_torque_noise);
            }
        }
        let message = Message {
            sequence,
            reflected: s.last_client_sequence,
            state: s.state,
            quality: s.quality,
            mode: s.mode(c),
            period_ms: c.send_period_ms,
            receive_multiplier: c.receive_multiplier,
            ipo: c.start,
            measured,
            commanded: self.arm.q_cmd,
            measured_torque: self.arm.measured_torque(c),
            torque: self.arm.torque,
            external_torque,
            time: now,
        };
        let datagram = wire::monitoring(c.wire, &message);
        self.report.cycles.push(CycleLog {
            sequence,
            state: s.state,
            quality: s.quality,
            ipo: c.start,
            measured: self.arm.q,
            commanded: self.arm.q_cmd,
            torque: self.arm.torque,
            external_torque: self.arm.external_torque,
            delivered: None,
        });
        self.session.sent(sequence, now);
        self.downlink.send(now, datagram);
        self.cycle += 1;
        let next = self.due + self.period();
        self.due = if now < next {
            next
        } else {
            now + self.period()
        };
        if self.cycle == self.cycles_total() {
            self.downlink.flush();
        }
    }
}
