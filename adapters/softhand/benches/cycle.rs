//! One 1 kHz master cycle: decode the feedback PDO (TPDO1), update the CiA 402
//! state machine and the grasp logic, encode the set-point PDO (RPDO1) and
//! SYNC; every tenth cycle also the hand's heartbeat in and the master's out.
//! The master is first brought to Operation enabled and closing against the
//! simulated hand; the timed loop then feeds it feedback frames directly, so
//! no simulator and no bus is timed. Also prints the bus load of the cyclic
//! traffic at 1 Mbit/s.

use criterion::{Criterion, criterion_group, criterion_main};
use ergo_hal_sim::hand::{Bus, HandParams, SimHand};
use ergo_softhand::busload::{cyclic_load, frame_bits};
use ergo_softhand::cia402::State;
use ergo_softhand::wire::pdo::Feedback;
use ergo_softhand::{CanFrame, Command, Driver, HandConfig, Master, Phase};
use std::hint::black_box;

/// A master at Operation enabled, and the time it got there.
fn running_master() -> (Master, u64) {
    let bus = Bus::new();
    let mut driver = Driver::new(
        bus.port(),
        Master::new(HandConfig::default()).expect("config"),
    );
    let mut hand = SimHand::new(bus.port(), HandParams::default());
    for ms in 0..5000u64 {
        let s = driver.cycle(ms * 1000, Command::Open);
        hand.step(ms * 1000);
        if s.phase == Phase::Running && s.drive == Some(State::OperationEnabled) {
            return (driver.into_parts().1, ms * 1000);
        }
    }
    panic!("the master did not reach Operation enabled");
}

fn cycle(c: &mut Criterion) {
    let (mut master, mut now) = running_master();
    let heartbeat = CanFrame::standard(0x705, &[0x05]).expect("heartbeat");
    let mut k = 0u32;
    c.bench_function("softhand master cycle (TPDO in, RPDO + SYNC out)", |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            now += 1000;
            let fb = Feedback {
                statusword: 0x0237,
                position: (k % 19_000) as i32,
                current_permille: 150,
            };
            let mut data = [0; 8];
            let _ = fb.emit(&mut data);
            let tpdo = CanFrame::standard(0x185, &data).expect("tpdo");
            master.on_frame(black_box(&tpdo), now);
            if k.is_multiple_of(10) {
                master.on_frame(&heartbeat, now);
            }
            black_box(master.cycle(now, Command::Close(19_000)).len())
        });
    });
    assert_eq!(
        master.status().phase,
        Phase::Running,
        "the timed loop stayed in the running phase"
    );

    let load = cyclic_load(&HandConfig::default());
    println!(
        "bus load at 1 Mbit/s, one hand at 1 kHz: nominal {:.1} %, worst-case stuffing {:.1} % \
         (RPDO1 {}/{} bits, SYNC {}/{}, TPDO1 {}/{}, heartbeats {}/{} bits every 10 ms each)",
        100.0 * load.nominal_share(1e6),
        100.0 * load.worst_share(1e6),
        frame_bits(6, false, false),
        frame_bits(6, false, true),
        frame_bits(0, false, false),
        frame_bits(0, false, true),
        frame_bits(8, false, false),
        frame_bits(8, false, true),
        frame_bits(1, false, false),
        frame_bits(1, false, true),
    );
}

criterion_group!(benches, cycle);
criterion_main!(benches);
