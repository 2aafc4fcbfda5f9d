//! The master's 1 kHz cycle does not allocate: a counting global allocator,
//! armed only around the driver's cycles on this thread (receive the
//! feedback PDO, run the state machine and grasp logic, send RPDO1, SYNC and
//! the heartbeat), must see no allocation through boot, configuration,
//! enabling, a grasp and a fault.

use ergo_hal_sim::hand::{Bus, HandParams, Object, SimHand};
use ergo_softhand::{Command, Driver, GraspState, HandConfig, Master, Phase};
use ergo_tests::alloc_count::{Counting, counted};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn the_master_cycle_does_not_allocate() {
    // The canary: the counter works.
    let (_, n) = counted(|| std::hint::black_box(vec![1u8; 16]));
    assert_eq!(n, 1);

    let bus = Bus::new();
    let mut driver = Driver::new(
        bus.port(),
        Master::new(HandConfig::default()).expect("config"),
    );
    let mut hand = SimHand::new(bus.port(), HandParams::default());
    hand.set_object(Some(Object {
        contact: 9000.0,
        stiffness: 0.5,
    }));
    let mut total = 0;
    let mut seen_holding = false;
    for ms in 0..3000u64 {
        let command = if ms < 2500 {
            Command::Close(19_000)
        } else {
            Command::Open
        };
        if ms == 2000 {
            hand.inject_over_current();
        }
        let now = ms * 1000;
        let (status, n) = counted(|| driver.cycle(now, command));
        total += n;
        seen_holding |= status.grasp == GraspState::Holding;
        hand.step(now);
    }
    assert!(seen_holding, "the run reached a grasp");
    assert_eq!(
        driver.master().status().phase,
        Phase::Stopped,
        "and the fault"
    );
    assert_eq!(total, 0, "the master's cycle allocated");
}
