//! The simulated controller in real time over real UDP on 127.0.0.1: a
//! thread polls the [`Lbr`] core on the machine's clock and sends what it
//! hands out; a receiver thread stamps each reply with its arrival time.
//! Faults act in the core's links, as in virtual time.

use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use ergo_core::time::Instant;

use super::config::LbrConfig;
use super::controller::Lbr;
use super::report::Report;

/// A handle on the external wrench acting on the simulated arm, settable
/// from any thread: force and moment at the TCP, base-frame axes (N, N·m).
/// A non-finite wrench acts as zero.
#[derive(Debug, Clone, Default)]
pub struct ExternalForce(Arc<Mutex<[f64; 6]>>);

impl ExternalForce {
    /// Sets the wrench `[fx, fy, fz, mx, my, mz]` from the next cycle on.
    pub fn set(&self, wrench: [f64; 6]) {
        *self.0.lock().unwrap_or_else(|e| e.into_inner()) = wrench;
    }

    /// The current wrench, as set.
    #[must_use]
    pub fn get(&self) -> [f64; 6] {
        *self.0.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// The machine's clock as the core's [`Instant`]s, from an epoch.
#[derive(Debug, Clone, Copy)]
struct Clock(std::time::Instant);

impl Clock {
    fn now(self) -> Instant {
        Instant::from_micros(self.0.elapsed().as_micros() as u64)
    }
}

/// A running simulator thread.
#[derive(Debug)]
pub struct LbrSim {
    addr: SocketAddr,
    external: ExternalForce,
    stop: Arc<AtomicBool>,
    thread: JoinHandle<std::io::Result<Report>>,
}

impl LbrSim {
    /// Checks `config`, binds a socket on 127.0.0.1 and starts the
    /// controller thread, which speaks to `client`.
    ///
    /// # Errors
    /// `InvalidInput` naming the setting out of range; the socket's errors.
    pub fn spawn(config: LbrConfig, client: SocketAddr) -> std::io::Result<Self> {
        let lbr = Lbr::new(config)
            .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidInput, e))?;
        let socket = UdpSocket::bind(SocketAddr::from(([127, 0, 0, 1], 0)))?;
        let addr = socket.local_addr()?;
        let stop = Arc::new(AtomicBool::new(false));
        let external = ExternalForce::default();
        let (flag, wrench) = (Arc::clone(&stop), external.clone());
        let thread = std::thread::spawn(move || run(lbr, &socket, client, &flag, &wrench));
        Ok(Self {
            addr,
            external,
            stop,
            thread,
        })
    }

    /// The handle on the external wrench at the TCP.
    #[must_use]
    pub fn external_force(&self) -> ExternalForce {
        self.external.clone()
    }

    /// The controller's address (give it to the client).
    #[must_use]
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Asks the run to end after the current cycle (datagrams still
    /// delayed in the link are not sent).
    pub fn stop(&self) {
        self.stop.store(true, Ordering::Relaxed);
    }

    /// Waits for the run to end and returns its report.
    ///
    /// # Errors
    /// The socket's errors, or a panicked thread.
    pub fn join(self) -> std::io::Result<Report> {
        self.thread
            .join()
            .unwrap_or_else(|_| Err(std::io::Error::other("simulator thread panicked")))
    }
}

/// The controller thread: replies in, the core polled, datagrams out, then
/// a sleep until the core's next due time.
fn run(
    mut lbr: Lbr,
    socket: &UdpSocket,
    client: SocketAddr,
    stop: &AtomicBool,
    external: &ExternalForce,
) -> std::io::Result<Report> {
    let clock = Clock(std::time::Instant::now());
    let done = Arc::new(AtomicBool::new(false));
    let (tx, replies) = mpsc::channel();
    let receiver = {
        let (socket, done) = (socket.try_clone()?, Arc::clone(&done));
        std::thread::spawn(move || receive(&socket, client, clock, &done, &tx))
    };
    let mut result = Ok(());
    while !stop.load(Ordering::Relaxed) {
        lbr.set_external_force(external.get());
        for (at, bytes) in replies.try_iter() {
            lbr.receive(at, &bytes);
        }
        let now = clock.now();
        while let Some(datagram) = lbr.poll(now) {
            if let Err(e) = socket.send_to(&datagram, client) {
                result = Err(e);
                break;
            }
        }
        let Some(next) = lbr.next_due().filter(|_| result.is_ok()) else {
            break;
        };
        let wait = next.since(clock.now()).total_micros();
        std::thread::sleep(std::time::Duration::from_micros(wait));
    }
    done.store(true, Ordering::Relaxed);
    let received = receiver
        .join()
        .unwrap_or_else(|_| Err(std::io::Error::other("receiver thread panicked")));
    result.and(received).map(|()| lbr.into_report())
}

/// Receiver thread: stamps every datagram from the client on arrival.
fn receive(
    socket: &UdpSocket,
    client: SocketAddr,
    clock: Clock,
    done: &AtomicBool,
    tx: &Sender<(Instant, Vec<u8>)>,
) -> std::io::Result<()> {
    socket.set_read_timeout(Some(std::time::Duration::from_millis(50)))?;
    let mut buf = [0u8; 1500];
    while !done.load(Ordering::Relaxed) {
        match socket.recv_from(&mut buf) {
            Ok((n, from)) if from == client => {
                if tx.send((clock.now(), buf[..n].to_vec())).is_err() {
                    return Ok(());
                }
            }
            Ok(_) => {}
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}
