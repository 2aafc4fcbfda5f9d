//! The simulated SoftHand grasps, holds and releases a part: the
//! `ergo-softhand` master and the simulated hand of `ergo-hal-sim` on the
//! in-process CAN bus, 1 kHz in lockstep, printing the CiA 402 state, the
//! closure and the current as they change.
//!
//! `cargo run -p ergo-examples --bin softhand-grasp`

use ergo_hal_sim::hand::{Bus, HandParams, Object, SimHand};
use ergo_softhand::{Command, Driver, GraspState, HandConfig, Master, Status};

/// What the application asks, by time (ms).
fn command_at(ms: u64) -> Command {
    match ms {
        0..600 => Command::Open,
        600..2600 => Command::Close(19_000),
        2600..3800 => Command::Open,
        _ => Command::Disable,
    }
}

fn print(ms: u64, s: &Status) {
    let drive = s.drive.map_or_else(|| "-".to_owned(), |d| format!("{d:?}"));
    println!(
        "{ms:>5} ms  {:<12} {:<20} {:<8} closure {:>6}  target {:>6}  current {:>5} mA",
        format!("{:?}", s.phase),
        drive,
        format!("{:?}", s.grasp),
        s.position,
        s.target,
        s.current_ma
    );
}

fn main() {
    let bus = Bus::new();
    let master = match Master::new(HandConfig::default()) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let mut driver = Driver::new(bus.port(), master);
    let mut hand = SimHand::new(bus.port(), HandParams::default());
    // A part whose surface the fingers meet at closure 9000, fairly stiff.
    hand.set_object(Some(Object {
        contact: 9000.0,
        stiffness: 0.5,
    }));
    let mut last: Option<Status> = None;
    let mut held = false;
    for ms in 0..4000u64 {
        let s = driver.cycle(ms * 1000, command_at(ms));
        hand.step(ms * 1000);
        held |= s.grasp == GraspState::Holding;
        let changed =
            last.is_none_or(|l| (l.phase, l.drive, l.grasp) != (s.phase, s.drive, s.grasp));
        if changed || ms.is_multiple_of(250) {
            print(ms, &s);
        }
        last = Some(s);
    }
    let c = driver.master().counters();
    println!(
        "frames received {}, unexpected {}, malformed {}, missed feedback {}, EMCY {}",
        c.received, c.unexpected, c.malformed, c.missed_feedback, c.emcy
    );
    if !held {
        eprintln!("the hand never held the part");
        std::process::exit(1);
    }
}
