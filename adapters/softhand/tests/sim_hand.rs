//! The master and the simulated hand on the in-process bus, in lockstep at
//! 1 kHz: boot → configure → enable → grasp an object → hold → release →
//! disable, and the safe behaviours on a lost heartbeat, an over-current
//! EMCY, a lossy bus and a silent node.

use ergo_hal_sim::faults::{Faults, Window};
use ergo_hal_sim::hand::{Bus, HandParams, Object, SimHand};
use ergo_softhand::cia402::{State, od};
use ergo_softhand::wire::emcy::Code;
use ergo_softhand::wire::heartbeat::State as NmtState;
use ergo_softhand::{Command, Driver, Fault, GraspState, HandConfig, Master, Phase, Status};

struct Rig {
    driver: Driver<ergo_hal_sim::hand::Port>,
    hand: SimHand,
    now_us: u64,
}

impl Rig {
    fn new() -> Self {
        let bus = Bus::new();
        let master = Master::new(HandConfig::default()).expect("config");
        let driver = Driver::new(bus.port(), master);
        let hand = SimHand::new(bus.port(), HandParams::default());
        Self {
            driver,
            hand,
            now_us: 0,
        }
    }

    /// One millisecond: the master's cycle, then the hand's step.
    fn tick(&mut self, command: Command) -> Status {
        let status = self.driver.cycle(self.now_us, command);
        self.hand.step(self.now_us);
        self.now_us += 1000;
        status
    }

    /// Ticks until `done` holds (at most `limit_ms`), returning the status.
    fn until(&mut self, command: Command, limit_ms: u32, done: impl Fn(&Status) -> bool) -> Status {
        for _ in 0..limit_ms {
            let s = self.tick(command);
            if done(&s) {
                return s;
            }
        }
        panic!("not reached in {limit_ms} ms: {:?}", self.tick(command));
    }

    fn enabled(&mut self) -> Status {
        self.until(Command::Open, 2000, |s| {
            s.phase == Phase::Running && s.drive == Some(State::OperationEnabled)
        })
    }
}

/// A node that sends nothing at all (crashed or disconnected).
fn silent() -> Faults {
    Faults {
        stall: Some(Window::ALWAYS),
        ..Faults::default()
    }
}

/// Every frame lost with probability `p`.
fn loss(p: f64, seed: u64) -> Faults {
    Faults {
        loss: p,
        seed,
        ..Faults::default()
    }
}

fn object() -> Object {
    Object {
        contact: 9000.0,
        stiffness: 0.5,
    }
}

#[test]
fn boot_enable_grasp_hold_release_disable() {
    let mut rig = Rig::new();
    let s = rig.enabled();
    assert_eq!(s.grasp, GraspState::Open);
    assert_eq!(rig.hand.nmt_state(), NmtState::Operational);
    // The configuration the master wrote is in the hand's dictionary.
    let d = rig.hand.dictionary();
    assert_eq!(d.mode, 8);
    assert_eq!(d.limits, (0, 19_000));
    assert_eq!(d.max_current, 750, "1500 mA of a 2000 mA motor");
    assert_eq!(d.producer_ms, 10);
    assert_eq!(d.consumer, 0x0001_0032);
    assert_eq!(d.abort_option, 2);
    assert_eq!(rig.driver.master().rated_current_ma(), 2000);
    assert_eq!(d.read(od::STATUSWORD).map(|v| v.to_u32() & 0x6F), Ok(0x27));

    rig.hand.set_object(Some(object()));
    let s = rig.until(Command::Close(19_000), 3000, |s| {
        s.grasp == GraspState::Holding
    });
    let contact = s.position;
    assert!((8800..10_500).contains(&contact), "contact at {contact}");
    // Holding: the current settles at the limit, the closure stays put.
    for _ in 0..500 {
        let s = rig.tick(Command::Close(19_000));
        assert_eq!(s.grasp, GraspState::Holding);
    }
    let s = rig.tick(Command::Close(19_000));
    assert!(
        (1400..=1500).contains(&s.current_ma),
        "hold current {} mA",
        s.current_ma
    );
    assert!(rig.hand.hand().limited);

    let s = rig.until(Command::Open, 3000, |s| s.grasp == GraspState::Open);
    assert!(s.position <= 300, "opened to {}", s.position);
    let s = rig.until(Command::Disable, 100, |s| {
        s.drive == Some(State::ReadyToSwitchOn)
    });
    assert_eq!(s.phase, Phase::Running);
    let c = rig.driver.master().counters();
    assert_eq!((c.malformed, c.missed_feedback, c.emcy), (0, 0, 0), "{c:?}");
}

#[test]
fn free_close_reaches_the_target_without_contact() {
    let mut rig = Rig::new();
    let _ = rig.enabled();
    let s = rig.until(Command::Close(15_000), 3000, |s| {
        s.grasp == GraspState::Closed
    });
    assert!((s.position - 15_000).abs() <= 300, "{}", s.position);
    assert!(s.current_ma < 800);
    // A target beyond the closure is clamped to the configured limit.
    let s = rig.until(Command::Close(40_000), 3000, |s| {
        s.grasp == GraspState::Closed
    });
    assert_eq!(s.target, 19_000);
}

#[test]
fn a_slipping_object_is_reported() {
    let mut rig = Rig::new();
    let _ = rig.enabled();
    rig.hand.set_object(Some(object()));
    let _ = rig.until(Command::Close(19_000), 3000, |s| {
        s.grasp == GraspState::Holding
    });
    rig.hand.set_object(None);
    let s = rig.until(Command::Close(19_000), 1000, |s| {
        s.grasp == GraspState::Slipped
    });
    assert!(s.current_ma < 400);
}

#[test]
fn a_silent_hand_is_stopped_as_heartbeat_lost() {
    let mut rig = Rig::new();
    let _ = rig.enabled();
    rig.hand.set_object(Some(object()));
    let _ = rig.until(Command::Close(19_000), 3000, |s| {
        s.grasp == GraspState::Holding
    });
    rig.hand.set_faults(Faults::default(), silent());
    let s = rig.until(Command::Close(19_000), 200, |s| s.phase == Phase::Stopped);
    // Missing feedback is noticed first or the heartbeat is: both are safe.
    assert!(
        matches!(s.fault, Some(Fault::HeartbeatLost | Fault::FeedbackLost)),
        "{:?}",
        s.fault
    );
    assert_eq!(s.grasp, GraspState::Fault);
    // In the safe state the master sends quick stop with the target frozen.
    let held = s.target;
    for _ in 0..100 {
        assert_eq!(rig.tick(Command::Close(19_000)).target, held);
    }
    assert_eq!(rig.hand.drive_state(), State::QuickStopActive);
    // The hand speaks again; a reset reboots and reconfigures it.
    rig.hand.set_faults(Faults::default(), Faults::default());
    let now = rig.now_us;
    rig.driver.master_mut().reset(now);
    let s = rig.enabled();
    assert_eq!(s.fault, None);
}

#[test]
fn the_hand_switches_off_when_the_master_stops() {
    // The qb watchdog as a heartbeat consumer: no master heartbeat for
    // 50 ms, and the hand disables its voltage (0x6007 = 2) and sends EMCY.
    let mut rig = Rig::new();
    let _ = rig.enabled();
    for _ in 0..60 {
        rig.hand.step(rig.now_us);
        rig.now_us += 1000;
    }
    assert_eq!(rig.hand.drive_state(), State::SwitchOnDisabled);
    // The master, back, sees the EMCY and stops.
    let s = rig.tick(Command::Open);
    assert_eq!(
        s.fault,
        Some(Fault::Emcy {
            code: Code::HeartbeatLost,
            register: 0x11
        })
    );
}

#[test]
fn an_over_current_emcy_stops_and_a_reset_resumes() {
    let mut rig = Rig::new();
    let _ = rig.enabled();
    let _ = rig.until(Command::Close(12_000), 3000, |s| s.position > 5000);
    rig.hand.inject_over_current();
    let s = rig.until(Command::Close(12_000), 10, |s| s.phase == Phase::Stopped);
    assert_eq!(
        s.fault,
        Some(Fault::Emcy {
            code: Code::OverCurrent,
            register: 0x03
        })
    );
    assert_eq!(rig.driver.master().counters().emcy, 1);
    let s = rig.until(Command::Close(12_000), 50, |s| {
        s.drive == Some(State::Fault)
    });
    assert_eq!(s.grasp, GraspState::Fault);
    // Reset: fault reset edge, then enabled again, and the grasp goes on.
    let now = rig.now_us;
    rig.driver.master_mut().reset(now);
    let s = rig.enabled();
    assert_eq!(s.fault, None);
    let _ = rig.until(Command::Close(12_000), 3000, |s| {
        s.grasp == GraspState::Closed
    });
}

#[test]
fn a_lossy_bus_is_survived_and_counted() {
    let mut rig = Rig::new();
    rig.hand.set_faults(loss(0.02, 7), loss(0.02, 8));
    // SDO retries carry the configuration through 2 % loss each way.
    let _ = rig.enabled();
    let s = rig.until(Command::Close(15_000), 4000, |s| {
        s.grasp == GraspState::Closed
    });
    assert_eq!(s.phase, Phase::Running);
    let c = *rig.driver.master().counters();
    assert!(c.missed_feedback > 0, "{c:?} {:?}", rig.hand.counters());
    assert!(rig.hand.rx_faults().lost > 0 && rig.hand.tx_faults().lost > 0);
}

/// Records what the hand sends during boot → enable → grasp → hold, as the
/// session seed of the fuzz target `softhand_frames` (record format of
/// `ergo_softhand::fuzzing`).
#[test]
#[ignore = "writes fuzz/corpus/softhand_frames/session; run by hand"]
fn write_fuzz_session_seed() {
    let bus = Bus::new();
    let sniffer = bus.port();
    let master = Master::new(HandConfig::default()).expect("config");
    let mut rig = Rig {
        driver: Driver::new(bus.port(), master),
        hand: SimHand::new(bus.port(), HandParams::default()),
        now_us: 0,
    };
    rig.hand.set_object(Some(object()));
    let mut seed = Vec::new();
    let mut command = Command::Open;
    for ms in 0..1500 {
        if ms == 300 {
            command = Command::Close(19_000);
        }
        let _ = rig.tick(command);
        while let Ok(Some(f)) = sniffer.try_receive() {
            let id = f.cob_id().expect("standard");
            // Only what the master receives: the hand's frames.
            if id & 0x7F != 5 || id == 0x205 || id == 0x605 {
                continue;
            }
            let data = embedded_can::Frame::data(&f);
            let cmd = if command == Command::Open { 0x00 } else { 0x10 };
            seed.push(data.len() as u8 | cmd);
            seed.extend_from_slice(&id.to_be_bytes());
            seed.extend_from_slice(data);
        }
    }
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fuzz/corpus/softhand_frames/session"
    );
    std::fs::write(path, &seed).expect("write seed");
}

#[test]
fn the_blocking_driver_runs_the_same_session() {
    let bus = Bus::new();
    let master = Master::new(HandConfig::default()).expect("config");
    let mut driver = Driver::new(bus.port(), master);
    let mut hand = SimHand::new(bus.port(), HandParams::default());
    let mut status = None;
    for ms in 0..3000u64 {
        // Receive exactly what is waiting, so the blocking receive never waits.
        while driver.can().pending() > 0 {
            driver.receive_blocking(ms * 1000).expect("no overrun");
        }
        let s = driver.cycle_blocking(ms * 1000, Command::Close(15_000));
        hand.step(ms * 1000);
        if s.grasp == GraspState::Closed {
            status = Some(s);
            break;
        }
    }
    let s = status.expect("closed through the blocking driver");
    assert_eq!(s.drive, Some(State::OperationEnabled));
    assert_eq!(driver.counters().tx_errors, 0);
}

#[test]
fn without_fresh_feedback_the_target_is_frozen_then_the_hand_stopped() {
    let mut rig = Rig::new();
    let _ = rig.enabled();
    let s = rig.until(Command::Close(19_000), 3000, |s| s.target > 5000);
    assert_eq!(s.grasp, GraspState::Closing);
    // Every frame of the hand is lost from now on.
    rig.hand.set_faults(Faults::default(), loss(1.0, 3));
    let _ = rig.tick(Command::Close(19_000)); // the last TPDO already queued
    let frozen = rig.tick(Command::Close(19_000)).target;
    for _ in 0..4 {
        let s = rig.tick(Command::Close(19_000));
        assert_eq!(s.phase, Phase::Running);
        assert_eq!(s.target, frozen, "no new motion from stale data");
    }
    let s = rig.until(Command::Close(19_000), 10, |s| s.phase == Phase::Stopped);
    assert_eq!(s.fault, Some(Fault::FeedbackLost));
    assert!(rig.driver.master().counters().missed_feedback >= 5);
}

#[test]
fn a_hand_that_never_boots_is_reported() {
    let mut rig = Rig::new();
    rig.hand.set_faults(Faults::default(), silent());
    // Three NMT resets, 500 ms apart.
    let s = rig.until(Command::Open, 2000, |s| s.phase == Phase::Stopped);
    assert_eq!(s.fault, Some(Fault::NoBootUp));
    let text = s.fault.map(|f| f.to_string());
    assert_eq!(
        text.as_deref(),
        Some("no boot-up message after the NMT resets")
    );
    assert!(rig.now_us >= 1_500_000);
}

#[test]
fn an_sdo_abort_stops_the_configuration() {
    // A 500 mA motor cannot take a 1500 mA limit: 3000 ‰ is refused.
    let bus = Bus::new();
    let master = Master::new(HandConfig::default()).expect("config");
    let params = HandParams {
        rated_ma: 500,
        ..HandParams::default()
    };
    let mut rig = Rig {
        driver: Driver::new(bus.port(), master),
        hand: SimHand::new(bus.port(), params),
        now_us: 0,
    };
    let s = rig.until(Command::Open, 500, |s| s.phase == Phase::Stopped);
    assert_eq!(
        s.fault,
        Some(Fault::SdoAbort {
            object: od::MAX_CURRENT,
            code: ergo_softhand::wire::sdo::AbortCode::ValueTooHigh
        })
    );
    let text = s.fault.map(|f| f.to_string());
    assert_eq!(
        text.as_deref(),
        Some("SDO transfer of 0x6073:0 aborted with 0x06090031")
    );
    // Nothing cyclic is sent to a hand that never ran.
    assert!(rig.driver.master().status().drive.is_none());
}

#[test]
fn an_sdo_server_that_stops_answering_times_out_after_one_retry() {
    let mut rig = Rig::new();
    // The hand boots (its boot-up goes out), then hears nothing more.
    let _ = rig.tick(Command::Open);
    rig.hand.set_faults(loss(1.0, 5), Faults::default());
    let s = rig.until(Command::Open, 500, |s| s.phase == Phase::Stopped);
    assert!(
        matches!(s.fault, Some(Fault::SdoTimeout(_))),
        "{:?}",
        s.fault
    );
    assert_eq!(rig.driver.master().counters().sdo_retries, 1);
}

#[test]
fn spiked_position_feedback_reaches_the_master_as_sent() {
    // Value faults on the hand's TPDO: every position feedback 500 ticks
    // off, up or down, before encoding; the hand itself stays where it is.
    let mut rig = Rig::new();
    let _ = rig.enabled();
    let _ = rig.until(Command::Close(12_000), 3000, |s| {
        s.grasp == GraspState::Closed
    });
    rig.hand.set_faults(
        Faults::default(),
        Faults {
            spike: 1.0,
            spike_size: 500.0,
            seed: 4,
            ..Faults::default()
        },
    );
    let (mut up, mut down) = (0, 0);
    for k in 1..=20 {
        // The hand answers the next SYNC with the position it has now; the
        // master reads that TPDO one millisecond later.
        let truth = rig.hand.dictionary().position;
        let _ = rig.tick(Command::Close(12_000));
        let s = rig.tick(Command::Close(12_000));
        match s.position - truth {
            500 => up += 1,
            -500 => down += 1,
            d => panic!("feedback {} for {truth}: off by {d}", s.position),
        }
        assert_eq!(rig.hand.tx_faults().spiked, 2 * k);
    }
    assert!(up > 0 && down > 0, "{up} up, {down} down");
}
