//! Interop: python-canopen (an independent CANopen master) drives the
//! simulated hand through the socketcand bridge: identity, SDO
//! configuration, NMT, the CiA 402 state machine to OPERATION ENABLED, a
//! target closure. Skips with a message when Python, python-canopen or
//! python-can is missing (`pip install canopen python-can`; CI installs
//! them).

use std::process::Command;

use ergo_hal_sim::hand::{Bridge, Bus, HandParams, RealTime, SimHand};
use ergo_softhand::cia402::State;

fn python_with_canopen() -> Option<&'static str> {
    let ok = Command::new("python3")
        .args(["-c", "import canopen, can"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    ok.then_some("python3")
}

/// The integer `key` of a flat JSON object (the script's one output line).
fn field(json: &str, key: &str) -> i64 {
    let at = json
        .find(&format!("\"{key}\": "))
        .unwrap_or_else(|| panic!("{key} in {json}"));
    let rest = &json[at + key.len() + 4..];
    let end = rest.find([',', '}']).unwrap_or(rest.len());
    rest[..end]
        .trim()
        .parse()
        .unwrap_or_else(|_| panic!("{key} in {json}"))
}

#[test]
fn python_canopen_drives_the_simulated_hand() {
    let Some(python) = python_with_canopen() else {
        eprintln!(
            "SKIPPED: python3 with python-canopen and python-can not found (pip install canopen python-can)"
        );
        return;
    };
    let bus = Bus::new();
    let params = HandParams::default();
    let hand = RealTime::start(SimHand::new(bus.port(), params));
    let bridge = Bridge::start(&bus).expect("bridge");
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/interop/canopen_master.py"
    );
    let out = Command::new(python)
        .arg(script)
        .arg("127.0.0.1")
        .arg(bridge.addr().port().to_string())
        .arg(params.node.to_string())
        .arg("12000")
        .output()
        .expect("python3 runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "python-canopen master failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json = stdout.lines().last().expect("one line of JSON");
    let id = params.identity;
    assert_eq!(field(json, "device_type"), 0x0002_0192);
    assert_eq!(field(json, "vendor"), i64::from(id.vendor));
    assert_eq!(field(json, "product"), i64::from(id.product));
    assert_eq!(field(json, "revision"), i64::from(id.revision));
    assert_eq!(field(json, "serial"), i64::from(id.serial));
    assert_eq!(field(json, "rated_ma"), 2000);
    assert!(json.contains("\"state\": \"OPERATION ENABLED\""), "{json}");
    assert!(
        json.contains("\"op_mode\": \"CYCLIC SYNCHRONOUS POSITION\""),
        "{json}"
    );
    assert!(
        json.contains("\"heartbeat_state\": \"OPERATIONAL\""),
        "{json}"
    );
    assert_eq!(field(json, "statusword") & 0x6F, 0x27);
    assert!((field(json, "position") - 12_000).abs() <= 200, "{json}");
    // The hand's side agrees: what python wrote is in its dictionary.
    hand.with(|h| {
        let d = h.dictionary();
        assert_eq!(d.limits, (0, 19_000));
        assert_eq!(d.max_current, 600);
        assert_eq!(d.producer_ms, 100);
        assert_eq!(d.mode, 8);
        assert_eq!(d.target, 12_000);
        assert_eq!(h.drive_state(), State::OperationEnabled);
        assert!((h.hand().q - 12_000.0).abs() < 200.0);
    });
}
