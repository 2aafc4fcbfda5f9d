//! A socketcand text-protocol server on 127.0.0.1 (fact sheet section 5)
//! that joins one TCP client at a time to the in-process [`Bus`], so
//! python-can (`interface="socketcand"`) and python-canopen can drive the
//! simulated hand from another process.
//!
//! The server sends `< hi >`, answers `< open CH >` and `< rawmode >` with
//! `< ok >` (each on its own, since python-can reads each reply with a single
//! `recv`), then relays `< send ID DLC b0 … >` onto the bus and every bus
//! frame as `< frame ID SEC.USEC DATAHEX >` (3 hex digits for a standard
//! identifier, 8 for an extended one). Nothing is sent before rawmode is
//! acknowledged.

use std::io::{self, BufRead, BufReader, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::{self, JoinHandle};
use std::time::{Duration, Instant};

use embedded_can::{ExtendedId, Frame, Id, StandardId};
use ergo_softhand::CanFrame;

use super::bus::Bus;

/// A command from the client.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ClientCommand {
    /// `< open CH >`.
    Open(String),
    /// `< rawmode >`.
    RawMode,
    /// `< send ID DLC b… >`.
    Send(CanFrame),
    /// Anything else, kept as sent.
    Other(String),
}

/// Parses one `< … >` element (without surrounding whitespace).
#[must_use]
pub fn parse(element: &str) -> ClientCommand {
    let other = || ClientCommand::Other(element.to_owned());
    let Some(body) = element.strip_prefix('<').and_then(|s| s.strip_suffix('>')) else {
        return other();
    };
    let words: Vec<&str> = body.split_whitespace().collect();
    match words.as_slice() {
        ["open", channel] => ClientCommand::Open((*channel).to_owned()),
        ["rawmode"] => ClientCommand::RawMode,
        ["send", id, dlc, bytes @ ..] => {
            parse_send(id, dlc, bytes).map_or_else(other, ClientCommand::Send)
        }
        _ => other(),
    }
}

fn parse_send(id: &str, dlc: &str, bytes: &[&str]) -> Option<CanFrame> {
    let raw = u32::from_str_radix(id, 16).ok()?;
    let id = if id.len() <= 3 {
        Id::Standard(StandardId::new(u16::try_from(raw).ok()?)?)
    } else {
        Id::Extended(ExtendedId::new(raw)?)
    };
    let dlc = usize::from_str_radix(dlc, 16).ok()?;
    if dlc != bytes.len() || dlc > 8 {
        return None;
    }
    let mut data = [0u8; 8];
    for (d, b) in data.iter_mut().zip(bytes) {
        *d = u8::from_str_radix(b, 16).ok()?;
    }
    CanFrame::new(id, &data[..dlc])
}

/// Formats a bus frame as `< frame ID SEC.USEC DATAHEX >`.
#[must_use]
pub fn format_frame(frame: &CanFrame, since_start: Duration) -> String {
    let id = match frame.id() {
        Id::Standard(id) => format!("{:03X}", id.as_raw()),
        Id::Extended(id) => format!("{:08X}", id.as_raw()),
    };
    let data: String = frame.data().iter().map(|b| format!("{b:02X}")).collect();
    format!(
        "< frame {id} {}.{:06} {data} >",
        since_start.as_secs(),
        since_start.subsec_micros()
    )
}

/// The running server; dropping it stops it.
#[derive(Debug)]
pub struct Bridge {
    addr: SocketAddr,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

/// How often the server threads look at the stop flag.
const POLL: Duration = Duration::from_millis(20);

impl Bridge {
    /// Listens on an ephemeral port of 127.0.0.1 for clients of `bus`.
    ///
    /// # Errors
    /// The socket's error.
    pub fn start(bus: &Bus) -> io::Result<Self> {
        let listener = TcpListener::bind("127.0.0.1:0")?;
        listener.set_nonblocking(true)?;
        let addr = listener.local_addr()?;
        let stop = Arc::new(AtomicBool::new(false));
        let (bus, flag) = (bus.clone(), Arc::clone(&stop));
        let thread = thread::spawn(move || accept(&listener, &bus, &flag));
        Ok(Self {
            addr,
            stop,
            thread: Some(thread),
        })
    }

    /// The address to connect to.
    #[must_use]
    pub const fn addr(&self) -> SocketAddr {
        self.addr
    }
}

impl Drop for Bridge {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn accept(listener: &TcpListener, bus: &Bus, stop: &AtomicBool) {
    while !stop.load(Ordering::SeqCst) {
        match listener.accept() {
            Ok((stream, _)) => {
                // One client at a time; a failed session just ends.
                let _ = session(stream, bus, stop);
            }
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => thread::sleep(POLL),
            Err(_) => thread::sleep(POLL),
        }
    }
}

fn session(stream: TcpStream, bus: &Bus, stop: &AtomicBool) -> io::Result<()> {
    stream.set_nonblocking(false)?;
    stream.set_nodelay(true)?;
    let mut writer = stream.try_clone()?;
    writer.write_all(b"< hi >")?;
    stream.set_read_timeout(Some(POLL))?;
    let mut reader = BufReader::new(stream.try_clone()?);
    let port = bus.port();
    let opened = Instant::now();
    let relaying = Arc::new(AtomicBool::new(true));
    let mut relay: Option<JoinHandle<()>> = None;
    // Bytes of the element being read; a read timeout keeps them.
    let mut buf = Vec::new();
    let result = loop {
        if stop.load(Ordering::SeqCst) {
            break Ok(());
        }
        match reader.read_until(b'>', &mut buf) {
            Ok(0) => break Ok(()),
            Ok(_) if buf.last() == Some(&b'>') => {}
            Ok(_) => continue,
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
                ) =>
            {
                continue;
            }
            Err(e) => break Err(e),
        }
        let text = String::from_utf8_lossy(&buf).into_owned();
        buf.clear();
        let Some(start) = text.find('<') else {
            continue;
        };
        match parse(text[start..].trim()) {
            ClientCommand::Open(_) => writer.write_all(b"< ok >")?,
            ClientCommand::RawMode if relay.is_none() => {
                writer.write_all(b"< ok >")?;
                let (mut out, flag, rx) = (writer.try_clone()?, Arc::clone(&relaying), bus.port());
                relay = Some(thread::spawn(move || {
                    while flag.load(Ordering::SeqCst) {
                        if let Ok(Some(f)) = rx.receive_timeout(POLL) {
                            let line = format_frame(&f, opened.elapsed());
                            if out.write_all(line.as_bytes()).is_err() {
                                break;
                            }
                        }
                    }
                }));
            }
            ClientCommand::Send(f) => port.send(&f),
            ClientCommand::RawMode | ClientCommand::Other(_) => {}
        }
    };
    relaying.store(false, Ordering::SeqCst);
    if let Some(t) = relay {
        let _ = t.join();
    }
    result
}

#[cfg(test)]
mod test {
    use super::*;

    #[test]
    fn parses_what_python_can_sends() {
        // python-can's own formatting: `< send {id:03X} {dlc:X} {b:x}… >`.
        let f = CanFrame::standard(0x605, &[0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0]).expect("frame");
        assert_eq!(
            parse("< send 605 8 40 0 10 0 0 0 0 0 >"),
            ClientCommand::Send(f)
        );
        assert_eq!(
            parse("< send 080 0 >"),
            ClientCommand::Send(CanFrame::standard(0x80, &[]).expect("sync"))
        );
        assert_eq!(parse("< open can0 >"), ClientCommand::Open("can0".into()));
        assert_eq!(parse("< rawmode >"), ClientCommand::RawMode);
        assert!(matches!(
            parse("< send 605 3 1 2 >"),
            ClientCommand::Other(_)
        ));
        assert!(matches!(parse("< send 800 0 >"), ClientCommand::Other(_)));
        assert!(matches!(
            parse("< send 1FFFFFFF 1 zz >"),
            ClientCommand::Other(_)
        ));
        let ext = parse("< send 1FFFFFFF 1 aa >");
        assert!(matches!(ext, ClientCommand::Send(f) if f.is_extended()));
    }

    #[test]
    fn formats_what_python_can_reads() {
        let f = CanFrame::standard(0x585, &[0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00])
            .expect("frame");
        assert_eq!(
            format_frame(&f, Duration::from_micros(1_500_002)),
            "< frame 585 1.500002 4300100092010200 >"
        );
        let sync = CanFrame::standard(0x080, &[]).expect("sync");
        assert_eq!(
            format_frame(&sync, Duration::ZERO),
            "< frame 080 0.000000  >"
        );
    }
}
