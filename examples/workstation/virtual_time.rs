//! The cell in virtual time: the simulators stepped by this loop, no
//! threads, no sockets, no sleeps — the same wire bytes through the same
//! adapters and the same station as in real time, as fast as the machine
//! allows and the same on every run.
//!
//! Events, in time order: the LBR's cycles and datagrams (every FRI
//! period of the scenario), the suit's samples (every 1/[`SUIT_HZ`] s) and
//! their datagrams through a faulty [`Link`], the SoftHand's 1 ms steps,
//! the worker's steps (every FRI period). The station answers each FRI
//! message when it arrives; the reply reaches the LBR [`CLIENT_LATENCY`]
//! later.

use std::error::Error;

use ergo_cell::{Duration, Instant, Output};
use ergo_fri::Client;
use ergo_hal_sim::hand::Bus;
use ergo_hal_sim::lbr::Lbr;
use ergo_hal_sim::link::Link;
use ergo_hal_sim::net::Endpoint;

use crate::outcome::Outcome;
use crate::scenario::Scenario;
use crate::station::{Heard, Station, fri_session};
use crate::world::{self, LBR_ADDR, SUIT_ADDR, SUIT_HZ};

/// The time from a monitoring message's arrival to the reply's arrival at
/// the controller: the cycle's compute time and the network, fixed.
pub const CLIENT_LATENCY: Duration = Duration::from_micros(300);

/// A periodic timer in virtual time: the `k`-th tick at `k · period`,
/// rounded to the microsecond.
#[derive(Clone, Copy, Debug)]
struct Timer {
    period_us: f64,
    k: u64,
}

impl Timer {
    fn new(hz: f64) -> Self {
        Self {
            period_us: 1e6 / hz,
            k: 0,
        }
    }

    fn due(&self) -> Instant {
        Instant::from_micros((self.k as f64 * self.period_us).round() as u64)
    }

    /// Whether the tick is at `t`; if so, moves to the next.
    fn fires(&mut self, t: Instant) -> bool {
        let fired = self.due() <= t;
        self.k += u64::from(fired);
        fired
    }
}

/// Plays `scenario` in virtual time and returns what happened.
pub fn run(scenario: &Scenario) -> Result<Outcome, Box<dyn Error>> {
    let config = scenario.config();
    let q0 = world::home_joints(&config)?;
    let mut lbr = Lbr::new(world::lbr_config(scenario, &q0))?;
    let worker = world::worker(scenario)?;
    let mut suit = world::suit(scenario, &worker)?;
    let suit_faults = world::suit_faults(scenario);
    suit.set_faults(suit_faults);
    let mut suit_link: Link = Link::new(suit_faults);
    let bus = Bus::new();
    let mut hand = world::hand(&bus);
    let client = Client::new(Endpoint::new(), LBR_ADDR, fri_session()?);
    let mut station = Station::new(
        &config,
        &q0,
        client,
        Endpoint::new(),
        world::hand_driver(scenario, &bus)?,
    )?;
    let fri_hz = 1.0 / scenario.fri_period();
    let (mut samples, mut hand_steps, mut worker_steps) =
        (Timer::new(SUIT_HZ), Timer::new(1e3), Timer::new(fri_hz));
    let mut last: Option<Output<f64>> = None;
    while let Some(lbr_due) = lbr.next_due() {
        let timers = [samples.due(), hand_steps.due(), worker_steps.due()];
        let t = timers
            .into_iter()
            .chain(suit_link.next_due())
            .fold(lbr_due, Instant::min);
        if hand_steps.fires(t) {
            hand.step(t.total_micros());
        }
        if samples.fires(t) {
            for d in suit.sample(t.secs_f64())? {
                suit_link.send(t, d);
            }
        }
        while let Some(d) = suit_link.recv(t) {
            station.mvn_socket().deliver(d, SUIT_ADDR);
        }
        station.listen(t)?;
        while let Some(d) = lbr.poll(t) {
            station.fri().udp_mut().deliver(d, LBR_ADDR);
            let heard = Heard::of(&station.fri().receive().map_err(|e| format!("{e:?}"))?);
            if let Heard::Due(due) = heard {
                last = Some(station.serve(t, world::tool(&worker), due)?);
            }
            while let Some((reply, _)) = station.fri().udp_mut().sent() {
                lbr.receive(t + CLIENT_LATENCY, &reply);
            }
        }
        if worker_steps.fires(t) {
            let push = world::react(
                &worker,
                last.as_ref(),
                &config,
                t.secs_f64(),
                scenario.fri_period(),
            );
            lbr.set_external_force(push);
        }
    }
    let report = lbr.into_report();
    let links = station.links(&report);
    Ok(Outcome::new(station.log, links, report, &config, &q0)?)
}
