//! A client driving a joint-space sine overlay against the simulator.

use std::net::{SocketAddr, UdpSocket};
use std::time::Duration;

use ergo_fri::udp::StdSocket;
use ergo_fri::{
    Client, CommandMode, Config, Counters, Cycle, Monitoring, Session, SessionState, Setpoint,
    Version,
};
use ergo_hal_sim::lbr::{LbrSim, Report, SimConfig};

/// Amplitude (rad) and frequency (Hz) of the overlay on joint 4.
pub(crate) const AMPLITUDE: f64 = 0.1;
pub(crate) const FREQUENCY: f64 = 0.5;

/// Binds the client socket, starts the simulator at it, and runs the client
/// until the simulator's run ends. Returns the simulator's report and the
/// client's counters.
pub(crate) fn run(
    version: Version,
    mode: CommandMode,
    configure: impl FnOnce(&mut SimConfig),
) -> (Report, Counters) {
    let socket = UdpSocket::bind(SocketAddr::from(([127, 0, 0, 1], 0))).expect("client socket");
    let mut config = SimConfig::new(
        ergo_hal_sim::lbr::Wire::Sunrise(version),
        socket.local_addr().expect("addr"),
        0,
    );
    configure(&mut config);
    let cycles = config.cycles;
    let period_s = f64::from(config.send_period_ms) * 1e-3;
    let sim = LbrSim::spawn(config).expect("simulator");
    // Generous timeout: the machine may be loaded; three in a row mean the
    // simulator has finished.
    let session = Session::new(Config::lbr_iiwa_14(version, mode)).expect("config");
    let mut client = Client::new(StdSocket::from_std(socket), sim.addr(), session);
    let mut active = 0u64;
    let mut app = |m: &Monitoring| {
        let mut q = m.ipo_joint_position().unwrap_or_default();
        active += 1;
        q[3] +=
            AMPLITUDE * (2.0 * std::f64::consts::PI * FREQUENCY * active as f64 * period_s).sin();
        Setpoint {
            joint_position: q,
            torque: [0.5; 7],
            wrench: [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        }
    };
    let mut timeouts = 0;
    let mut seen_idle = false;
    for _ in 0..(cycles * 4 + 100) {
        match client
            .cycle(Duration::from_millis(300), &mut app)
            .expect("transport")
        {
            Cycle::Timeout => timeouts += 1,
            Cycle::Handled(o) => {
                timeouts = 0;
                seen_idle |= o.state == SessionState::Idle;
            }
            _ => timeouts = 0,
        }
        if timeouts >= 3 || (seen_idle && timeouts >= 1) {
            break;
        }
    }
    let counters = *client.counters();
    (sim.join().expect("simulator run"), counters)
}

/// Whether `sub` occurs in `seq` in order (not necessarily adjacent).
pub(crate) fn in_order(seq: &[SessionState], sub: &[SessionState]) -> bool {
    let mut it = seq.iter();
    sub.iter().all(|s| it.any(|x| x == s))
}
