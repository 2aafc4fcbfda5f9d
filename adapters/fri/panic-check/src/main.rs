//! Proves that no input makes ergo-fri panic: every decoder, every encoder,
//! the client session and the client loop run here on bytes the optimiser cannot see
//! (`black_box`), and the panic handler is `panic-never`, which does not
//! link. `cargo build --release` in this folder succeeds only if no panic
//! is reachable from any of them.

#![no_std]
#![no_main]

use core::hint::black_box;

use cortex_m as _;
use cortex_m_rt::entry;
use ergo_fri::krc::{CmdRepr, MsrRepr};
use ergo_fri::{
    Client, Command, CommandMode, Config, Datagram, Monitoring, Session, Setpoint, Transport,
    Version,
};
use panic_never as _;

/// A transport whose datagrams the optimiser cannot predict.
struct Opaque;

impl Transport for Opaque {
    type Error = ();

    fn recv(&mut self, buffer: &mut [u8]) -> Result<Option<Datagram>, ()> {
        let from_controller = black_box(true);
        Ok(black_box(Some(Datagram {
            len: black_box(buffer.len()),
            from_controller,
        })))
    }

    fn try_recv(&mut self, buffer: &mut [u8]) -> Result<Option<Datagram>, ()> {
        self.recv(buffer).map(|d| d.filter(|_| black_box(false)))
    }

    fn send(&mut self, datagram: &[u8]) -> Result<(), ()> {
        black_box(datagram);
        Ok(())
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
    let mut client = Client::new(Opaque, other);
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
        black_box(client.cycle(&mut app).ok());
        black_box(&out);
    }
}
