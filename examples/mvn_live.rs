//! Live overloading torques from a (simulated) Xsens MVN suit.
//!
//! The simulated suit (`ergo-hal-sim`) streams a 75 kg, 1.80 m worker who
//! lifts a 3.4 kg tool with the right hand from knee to chest height every
//! 3 s, over UDP on 127.0.0.1 in the MVN network-stream format at 120 Hz.
//! ergo-mvn receives it (a socket feeding the sans-IO session, which gets
//! each datagram stamped on the program's clock) and maps it onto
//! ergo-core's whole-body model; for
//! every fresh body state ergo-core computes the overloading joint torques
//! ΔΓ of the tool (kim2021 eq. 8), with the CoM acceleration MVN streams
//! (type 24) and both feet on the ground, and five times a second this
//! prints them for the main joints. A state older than 50 ms is never used:
//! the program reports "stale" instead.
//!
//! Run with `cargo run -p ergo-examples --bin mvn-live [-- seconds]` (default 6 s).

use std::error::Error;
use std::net::UdpSocket;
use std::time::{Duration, Instant};

use ergo_core::body::Side;
use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_core::body::environment::Environment;
use ergo_core::body::kinematics::Kinematics;
use ergo_core::body::presets::whole_body;
use ergo_core::observe::cop::Stance;
use ergo_core::observe::load::{HandLoads, Tool};
use ergo_core::observe::overloading::overloading_torques;
use ergo_core::observe::sesc::Sesc;
use ergo_hal_sim::faults::Faults;
use ergo_hal_sim::suit::{Character, Streamer, Suit, SuitConfig, scripts};
use ergo_mvn::mapping::Mapping;
use ergo_mvn::receiver::Receiver;
use ergo_mvn::session::SessionConfig;
use nalgebra::Vector3;

/// The tool of kim2021 §4 (kg).
const TOOL_MASS: f64 = 3.4;
/// States older than this are not used.
const MAX_AGE: ergo_core::time::Duration = ergo_core::time::Duration::from_millis(50);
/// Columns: label and whole-body joint index.
const COLUMNS: [(&str, usize); 7] = [
    ("hip_r", whole_body::RIGHT_LEG),
    ("knee_r", whole_body::RIGHT_LEG + 3),
    ("ankle_r", whole_body::RIGHT_LEG + 4),
    ("lumbar", whole_body::LUMBAR),
    ("lum_bend", whole_body::LUMBAR + 1),
    ("shoulder_r", whole_body::RIGHT_ARM),
    ("elbow_r", whole_body::RIGHT_ARM + 3),
];

fn main() -> Result<(), Box<dyn Error>> {
    let seconds: f64 = std::env::args().nth(1).map_or(Ok(6.0), |s| s.parse())?;
    let a = Anthropometry::de_leva(Sex::Male, 75.0, 1.80)?;
    let model = whole_body::model(&a)?;
    let sesc = Sesc::from_model(&model);
    let env = Environment::default();
    let tool = Tool::new(TOOL_MASS, Vector3::zeros())?;

    let socket = UdpSocket::bind("127.0.0.1:0")?;
    let start = Instant::now();
    let mut receiver = Receiver::with_socket(
        socket,
        SessionConfig::default(),
        Mapping::whole_body(&model)?,
        start,
    );
    let suit = Suit::new(SuitConfig {
        rate_hz: 120.0,
        characters: vec![Character {
            id: 0,
            name: "worker".into(),
            anthropometry: a,
            script: scripts::lifting(&a, 3.0),
            props: 1,
            fingers: false,
        }],
        split_items: None,
        meta_every: 120,
        start_of_day_ms: 9 * 3_600_000,
    })?;
    let streamer = Streamer::start(suit, Faults::default(), receiver.local_addr()?)?;

    println!(
        "Overloading joint torque ΔΓ [N·m] of a {TOOL_MASS} kg tool in the right hand (kim2021 eq. 8),\n\
         live from the simulated MVN stream on {}; both feet on the ground.\n",
        receiver.local_addr()?
    );
    print!("{:>7} {:>7}", "t [s]", "sample");
    for (label, _) in COLUMNS {
        print!(" {label:>10}");
    }
    println!();

    let mut next_print = start;
    while start.elapsed().as_secs_f64() < seconds {
        receiver.poll(Duration::from_millis(20))?;
        let now = Instant::now();
        if now < next_print {
            continue;
        }
        next_print += Duration::from_millis(200);
        let t = now.duration_since(start).as_secs_f64();
        let Some(state) = receiver.session().fresh(MAX_AGE, receiver.instant(now)) else {
            println!("{t:>7.2}   stale: no body state younger than {MAX_AGE}, holding");
            continue;
        };
        let kin = Kinematics::compute(&model, &state.posture)?;
        let loads = HandLoads::tool(&kin, Side::Right, &tool, &env)?;
        let com_acc = state
            .com
            .and_then(|c| c.acceleration)
            .unwrap_or_else(Vector3::zeros);
        let ov = overloading_torques(&kin, &sesc, &loads, Stance::Double, &com_acc, &env)?;
        print!("{t:>7.2} {:>7}", state.sample);
        for (_, j) in COLUMNS {
            print!(" {:>10.2}", ov.torques[j]);
        }
        println!();
    }
    streamer.stop()?;
    let s = receiver.session().stats();
    println!(
        "\n{} datagrams, {} body states, {} malformed, {} late or duplicate, {} unmappable.",
        s.datagrams, s.updates, s.malformed, s.late_or_duplicate, s.unmappable
    );
    Ok(())
}
