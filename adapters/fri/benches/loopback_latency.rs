//! Round-trip latency of ergo-fri's client against hal-sim's simulated
//! controller over UDP on 127.0.0.1, at a 1 ms send period over 10,000
//! cycles (an overlay from cycle 200 to 9,900, FRI 2.7): the time from the
//! controller sending a monitoring message to it receiving the reply, as
//! the simulator's receiver thread timestamps it. Prints median, p99 and
//! max. `cargo bench -p ergo-fri --bench loopback_latency`.

use std::net::UdpSocket;
use std::time::Duration;

use ergo_fri::udp::StdSocket;
use ergo_fri::{
    Client, ClientCommandMode, CommandMode, Config, Cycle, Monitoring, Session, SessionState,
    Setpoint, Version,
};
use ergo_hal_sim::lbr::{LbrConfig, LbrSim, Overlay, Wire};

const CYCLES: u64 = 10_000;

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let v = Version::V2_7;
    let socket = UdpSocket::bind("127.0.0.1:0").expect("client socket");
    let mut config = LbrConfig::new(Wire::Sunrise(v), CYCLES);
    config.overlays = vec![Overlay {
        start: 200,
        end: CYCLES - 100,
        mode: ClientCommandMode::JointPosition,
    }];
    let sim = LbrSim::spawn(config, socket.local_addr().expect("addr")).expect("simulator");
    let mut client = Client::new(
        StdSocket::from_std(socket),
        sim.addr(),
        Session::new(Config::lbr_iiwa_14(v, CommandMode::JointPosition)).expect("config"),
    );
    let mut n = 0u64;
    let mut app = |m: &Monitoring| {
        n += 1;
        let mut q = m.ipo_joint_position().unwrap_or_default();
        q[3] += 0.1 * (n as f64 * 1e-3 * std::f64::consts::PI).sin();
        Setpoint {
            joint_position: q,
            ..Setpoint::default()
        }
    };
    loop {
        match client
            .cycle(Duration::from_millis(500), &mut app)
            .expect("transport")
        {
            Cycle::Timeout => break,
            Cycle::Handled(o) if o.state == SessionState::Idle => break,
            _ => {}
        }
    }
    let counters = *client.counters();
    let report = sim.join().expect("report");
    let mut lat = report.latencies_us();
    lat.sort_unstable();
    let pick = |p: f64| lat[((lat.len() - 1) as f64 * p).round() as usize];
    println!(
        "cycles sent: {}, replies: {}",
        report.cycles.len(),
        lat.len()
    );
    println!(
        "round trip (µs): median {}, p99 {}, p99.9 {}, max {}",
        pick(0.5),
        pick(0.99),
        pick(0.999),
        pick(1.0)
    );
    println!(
        "client: commands {}, holds after missed cycles {}, stale {}, missed {}, timeouts {}",
        counters.commands, counters.hold_missed, counters.stale, counters.missed, counters.timeouts
    );
    println!(
        "session states: {:?}, overlays aborted: {}",
        report.state_sequence(),
        report.aborted_overlays
    );
    let late = lat.iter().filter(|&&l| l > 1000).count();
    println!("replies later than the 1 ms period: {late}");
}
