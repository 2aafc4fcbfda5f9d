//! Proves that no input makes ergo-fri panic: every decoder, every encoder,
//! the client session (both phases, and `handle`) and the client loop (both
//! phases, and `cycle`) run here on bytes the optimiser cannot see
//! (`black_box`), and the panic handler is `panic-never`, which does not
//! link. `cargo build --release` in this folder succeeds only if no panic
//! is reachable from any of them.

#![no_std]
#![no_main]

use core::hint::black_box;
use core::net::SocketAddr;
use core::time::Duration;

use cortex_m as _;
use cortex_m_rt::entry;
use ergo_fri::krc::{CmdRepr, MsrRepr};
use ergo_fri::{
    Answer, Client, Command, CommandMode, Config, Event, Monitoring, Received, Session, Setpoint,
    Udp, UdpWait, Version,
};
use panic_never as _;

/// A socket whose datagrams the optimiser cannot predict.
struct Opaque;

impl Udp for Opaque {
    type Error = ();

    fn try_recv(&mut self, buf: &mut [u8]) -> Result<Option<(usize, SocketAddr)>, ()> {
        let from = black_box(SocketAddr::from(([192, 0, 2, 1], 30200)));
        Ok(black_box(Some((black_box(buf.len()), from))).filter(|_| black_box(true)))
    }

    fn send_to(&mut self, buf: &[u8], to: SocketAddr) -> Result<(), ()> {
        black_box((buf, to));
        Ok(())
    }
}

impl UdpWait for Opaque {
    fn recv_timeout(
        &mut self,
        buf: &mut [u8],
        timeout: Duration,
    ) -> Result<Option<(usize, SocketAddr)>, ()> {
        black_box(timeout);
        self.try_recv(buf)
    }
}

/// The application's answer, unknown to the optimiser.
fn answer(m: &Monitoring) -> Answer {
    if black_box(true) {
        Answer::Command(black_box(Setpoint {
            joint_position: m.ipo_joint_position().unwrap_or_default(),
            ..Setpoint::default()
        }))
    } else {
        Answer::Hold
    }
}

#[entry]
fn main() -> ! {
    let input = black_box([0u8; 1500]);
    let mut out = [0u8; 1500];
    let version = black_box(Version::V2_7);
    let config = black_box(Config::lbr_iiwa_14(
        version,
        CommandMode::JointPositionTorque,
    ));
    let (Ok(mut session), Ok(other)) = (Session::new(config), Session::new(config)) else {
        loop {}
    };
    let controller = black_box(SocketAddr::from(([192, 0, 2, 1], 30200)));
    let mut client = Client::new(Opaque, controller, other);
    let mut app = |m: &Monitoring| {
        black_box(Setpoint {
            joint_position: m.ipo_joint_position().unwrap_or_default(),
            ..Setpoint::default()
        })
    };
    loop {
        let n = black_box(0usize).min(input.len());
        let datagram = &input[..n];
        black_box(session.handle(datagram, &mut out, &mut app).ok());
        if let Ok(Event::Due(due)) = session.receive(datagram) {
            let (ticket, a) = (due.ticket, answer(due.monitoring));
            black_box(session.reply(ticket, a, &mut out).ok());
            black_box(session.reply(black_box(ticket), a, &mut out).ok());
        }
        if let Ok(m) = Monitoring::parse(version, datagram) {
            black_box(m.emit(version, &mut out).ok());
        }
        if let Ok(c) = Command::parse(version, datagram) {
            black_box(c.emit(version, &mut out).ok());
        }
        if let Ok(m) = MsrRepr::parse_bytes(datagram) {
            black_box(m.emit(&mut out).ok());
            black_box(CmdRepr::mirror(&m, 1).emit(&mut out).ok());
        }
        if let Ok(c) = CmdRepr::parse_bytes(datagram) {
            black_box(c.emit(&mut out).ok());
        }
        black_box(client.cycle(Duration::from_millis(1), &mut app).ok());
        if let Ok(Received::Event(Event::Due(due))) = client.receive() {
            let (ticket, a) = (due.ticket, answer(due.monitoring));
            black_box(client.reply(ticket, a).ok());
        }
        black_box(&out);
    }
}
