//! Drives a joint-space sine overlay on joint A4 of a simulated KUKA LBR
//! iiwa 14 through ergo-fri: hal-sim's controller runs on 127.0.0.1 and
//! speaks FRI 2.7 (length + protobuf + CRC-32), ergo-fri's client follows
//! its session states and commands `q = q_ipo + A sin(2π f t)`, answering
//! each monitoring message once in the client's two phases (wait, then
//! reply with the ticket). The program
//! prints every session-state change and, every 0.5 s of the overlay, the
//! tracking error between the commanded and the measured A4 position, then
//! the client's event counters.
//!
//! Run with `cargo run -p ergo-examples --bin fri-sine [-- --period-ms N]`
//! (send period 1-10 ms, default 2).

use std::net::UdpSocket;
use std::time::Duration;

use ergo_fri::udp::StdSocket;
use ergo_fri::{
    Answer, Client, ClientCommandMode, CommandMode, Config, Event, Received, Session, SessionState,
    Setpoint, Version,
};
use ergo_hal_sim::lbr::{LbrConfig, LbrSim, Overlay, Wire};

/// Sine amplitude (rad) and frequency (Hz) on A4.
const AMPLITUDE: f64 = 0.2;
const FREQUENCY: f64 = 0.5;
/// Overlay length (s) and the monitoring time before it (s).
const OVERLAY_S: f64 = 4.0;
const LEAD_S: f64 = 0.5;

fn period_ms() -> Result<u32, String> {
    let args: Vec<String> = std::env::args().collect();
    match args.iter().position(|a| a == "--period-ms") {
        None => Ok(2),
        Some(i) => args
            .get(i + 1)
            .and_then(|s| s.parse().ok())
            .filter(|p| (1..=10).contains(p))
            .ok_or_else(|| "--period-ms takes a whole number from 1 to 10".to_owned()),
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let period = period_ms()?;
    let dt = f64::from(period) * 1e-3;
    let cycles = |s: f64| (s / dt).round() as u64;
    let version = Version::V2_7;
    let socket = UdpSocket::bind("127.0.0.1:0")?;
    let mut config = LbrConfig::new(Wire::Sunrise(version), cycles(LEAD_S + OVERLAY_S + 0.5));
    config.send_period_ms = period;
    config.overlays = vec![Overlay {
        start: cycles(LEAD_S),
        end: cycles(LEAD_S + OVERLAY_S),
        mode: ClientCommandMode::JointPosition,
    }];
    let sim = LbrSim::spawn(config, socket.local_addr()?)?;
    println!(
        "simulated LBR iiwa 14 at {}, FRI 2.7, send period {period} ms",
        sim.addr()
    );
    let mut client = Client::new(
        StdSocket::from_std(socket),
        sim.addr(),
        Session::new(Config::lbr_iiwa_14(version, CommandMode::JointPosition))?,
    );

    let mut state = None;
    let mut active = 0u64;
    let mut printed_at = 0u64;
    loop {
        // Phase 1: the newest monitoring message, decoded and judged.
        let (ticket, answer, measured) = match client.wait(Duration::from_millis(500))? {
            Received::Nothing => break,
            Received::Foreign | Received::Rejected(_) => continue,
            Received::Event(Event::Silent { state: s, .. }) => {
                if state != Some(s) {
                    println!("session state: {s:?}");
                    state = Some(s);
                }
                if s == SessionState::Idle {
                    break;
                }
                continue;
            }
            Received::Event(Event::Due(due)) => {
                // The control cycle, once per message: a sine on A4 when the
                // session will send it, a hold (which it ignores) otherwise.
                let answer = if due.wants_setpoint() {
                    active += 1;
                    let mut q = due.monitoring.ipo_joint_position().unwrap_or_default();
                    let t = active as f64 * dt;
                    q[3] += AMPLITUDE * (2.0 * std::f64::consts::PI * FREQUENCY * t).sin();
                    Answer::Command(Setpoint {
                        joint_position: q,
                        ..Setpoint::default()
                    })
                } else {
                    Answer::Hold
                };
                let measured = due.monitoring.measured_joint_position();
                (due.ticket, answer, measured)
            }
        };
        // Phase 2: the reply to that very message, clamped and sent.
        let now = client.reply(ticket, answer)?.state;
        if state != Some(now) {
            println!("session state: {now:?}");
            state = Some(now);
        }
        if let (SessionState::CommandingActive, Some(measured)) = (now, measured) {
            let n = client.counters().commands;
            if n >= printed_at + cycles(0.5) {
                printed_at = n;
                let Some(sent) = client.session().last_sent().map(|q| q[3]) else {
                    continue;
                };
                println!(
                    "  t = {:4.2} s  A4 commanded {:+.4} rad  measured {:+.4} rad  tracking error {:+.2} mrad",
                    n as f64 * dt,
                    sent,
                    measured[3],
                    (sent - measured[3]) * 1e3
                );
            }
        }
    }
    let c = *client.counters();
    let report = sim.join()?;
    println!(
        "client: {} replies, {} commands, {} holds after missed cycles, {} clamped, {} decode errors, {} stale, {} timeouts",
        c.replies, c.commands, c.hold_missed, c.clamped, c.decode_errors, c.stale, c.timeouts
    );
    let mut lat = report.latencies_us();
    lat.sort_unstable();
    if let Some(&max) = lat.last() {
        println!(
            "controller: {} replies, median round trip {} µs, max {max} µs",
            lat.len(),
            lat[lat.len() / 2]
        );
    }
    Ok(())
}
