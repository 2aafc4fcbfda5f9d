//! The SocketCAN transport on a real socket (feature `socketcan`): runs the
//! master on `vcan0` for a few cycles when the kernel has CAN and the
//! interface exists, and skips with a message otherwise (fact sheet section
//! 4: these machines have no kernel CAN).
#![cfg(feature = "socketcan")]

use ergo_softhand::socketcan::{OpenError, open};
use ergo_softhand::{Command, Driver, HandConfig, Master};

#[test]
fn the_master_runs_on_vcan0_or_skips() {
    let socket = match open("vcan0") {
        Ok(s) => s,
        Err(e @ (OpenError::NoKernelCan(_) | OpenError::NoInterface(_))) => {
            eprintln!("SKIPPED: no SocketCAN here: {e}");
            return;
        }
        Err(e) => panic!("{e}"),
    };
    let mut driver = Driver::new(socket, Master::new(HandConfig::default()).expect("config"));
    for ms in 0..10u64 {
        let _ = driver.cycle(ms * 1000, Command::Open);
    }
    assert_eq!(driver.counters().tx_errors, 0);
}

#[test]
fn a_missing_interface_is_told_apart() {
    // Without kernel CAN: errno 97; with it: errno 19, no such device.
    match open("nocan9") {
        Err(OpenError::NoKernelCan(_) | OpenError::NoInterface(_)) => {}
        Err(e) => panic!("misclassified: {e}"),
        Ok(_) => panic!("opened an interface that does not exist"),
    }
}
