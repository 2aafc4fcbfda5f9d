//! The cell in real time over real UDP on 127.0.0.1: the simulated LBR,
//! suit and SoftHand each in their own thread at their own rates (the
//! real-time wrappers of the same cores as in virtual time), the station in
//! this thread, woken by each FRI message. A real controller, suit or hand
//! could take any simulator's place.

use std::error::Error;
use std::time::Duration;

use ergo_cell::{Instant, Output};
use ergo_fri::udp::StdSocket;
use ergo_fri::{Client, SessionState};
use ergo_hal_sim::hand::{Bus, RealTime};
use ergo_hal_sim::lbr::LbrSim;
use ergo_hal_sim::suit::Streamer;

use crate::outcome::Outcome;
use crate::scenario::Scenario;
use crate::station::{Heard, Station, fri_session};
use crate::world;

/// How long the station waits for an FRI message before it takes the
/// session for ended.
const WAIT: Duration = Duration::from_millis(500);

/// Plays `scenario` in real time and returns what happened.
pub fn run(scenario: &Scenario) -> Result<Outcome, Box<dyn Error>> {
    let config = scenario.config();
    let q0 = world::home_joints(&config)?;
    let worker = world::worker(scenario)?;
    let epoch = std::time::Instant::now();
    let clock =
        || Instant::from_micros(u64::try_from(epoch.elapsed().as_micros()).unwrap_or(u64::MAX));

    let mvn_socket = StdSocket::bind("127.0.0.1:0")?;
    let suit = world::suit(scenario, &worker)?;
    let streamer = Streamer::start(suit, world::suit_faults(scenario), mvn_socket.local_addr()?)?;
    let bus = Bus::new();
    let hand = RealTime::start(world::hand(&bus));
    let fri_socket = StdSocket::bind("127.0.0.1:0")?;
    let sim = LbrSim::spawn(world::lbr_config(scenario, &q0), fri_socket.local_addr()?)?;
    let force = sim.external_force();
    let client = Client::new(fri_socket, sim.addr(), fri_session()?);
    let mut station = Station::new(
        &config,
        &q0,
        client,
        mvn_socket,
        world::hand_driver(scenario, &bus)?,
    )?;

    let mut last: Option<Output<f64>> = None;
    loop {
        station.listen(clock())?;
        let heard = Heard::of(&station.fri().wait(WAIT).map_err(|e| format!("{e:?}"))?);
        let now = clock();
        match heard {
            Heard::Nothing | Heard::Silent(SessionState::Idle) => break,
            Heard::Ignored => continue,
            Heard::Silent(_) => {}
            Heard::Due(due) => last = Some(station.serve(now, world::tool(&worker), due)?),
        }
        force.set(world::react(
            &worker,
            last.as_ref(),
            &config,
            now.secs_f64(),
            scenario.fri_period(),
        ));
    }
    sim.stop();
    let report = sim.join()?;
    streamer.stop()?;
    drop(hand);
    let links = station.links(&report);
    Ok(Outcome::new(station.log, links, report, &config, &q0)?)
}
