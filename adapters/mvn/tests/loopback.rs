//! The simulated suit streams over UDP on 127.0.0.1 to the receiver: body
//! states arrive, match the script, and faults (loss, duplication,
//! reordering, truncation, a stall, a counter reset, other characters,
//! other sources, split samples) lead to the documented behaviour.
//!
//! The suit is stepped sample by sample and the receiver reads until it has
//! seen every datagram sent (or a generous timeout passes), so nothing here
//! depends on the machine's speed.

use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_core::body::presets::whole_body;
use ergo_hal_sim::faults::Faults;
use ergo_hal_sim::link::Link;
use ergo_hal_sim::suit::{Character, Suit, SuitConfig, scripts};
use ergo_mvn::mapping::Mapping;
use ergo_mvn::receiver::{Disposition, Receiver, ReceiverConfig};

const J: usize = whole_body::JOINTS;

fn anthropometry() -> Anthropometry<f64> {
    Anthropometry::de_leva(Sex::Male, 75.0, 1.80).expect("anthropometry")
}

fn character(id: u8) -> Character {
    let a = anthropometry();
    Character {
        id,
        name: format!("worker {id}"),
        anthropometry: a,
        script: scripts::lifting(&a, 2.0),
        props: 0,
        fingers: id == 0,
    }
}

fn suit(ids: &[u8], split_items: Option<u8>) -> Suit {
    Suit::new(SuitConfig {
        rate_hz: 60.0,
        characters: ids.iter().map(|&i| character(i)).collect(),
        split_items,
        meta_every: 10,
        start_of_day_ms: 8 * 3_600_000,
    })
    .expect("suit")
}

fn receiver(config: ReceiverConfig) -> Receiver<f64, J> {
    let model = whole_body::model(&anthropometry()).expect("model");
    let mapping = Mapping::whole_body(&model).expect("mapping");
    let socket = UdpSocket::bind("127.0.0.1:0").expect("bind");
    Receiver::with_socket(socket, config, mapping)
}

/// Sends `datagrams` and lets the receiver read until it has handled as
/// many (or 10 s pass).
fn deliver(tx: &UdpSocket, rx: &mut Receiver<f64, J>, datagrams: &[Vec<u8>]) -> Vec<Disposition> {
    let to = rx.local_addr().expect("addr");
    for d in datagrams {
        tx.send_to(d, to).expect("send");
    }
    let deadline = Instant::now() + Duration::from_secs(10);
    let mut seen = Vec::new();
    while seen.len() < datagrams.len() && Instant::now() < deadline {
        if let Some(d) = rx.poll(Duration::from_millis(200)).expect("poll") {
            seen.push(d);
        }
    }
    assert_eq!(seen.len(), datagrams.len(), "datagrams lost on loopback");
    seen
}

fn sender() -> UdpSocket {
    UdpSocket::bind("127.0.0.1:0").expect("bind")
}

#[test]
fn states_follow_the_script_and_other_characters_are_ignored() {
    let mut suit = suit(&[0, 1], None);
    let mut rx = receiver(ReceiverConfig::default());
    let tx = sender();
    for k in 0..30 {
        let t = f64::from(k) * suit.period();
        let sample = suit.next_sample();
        let out = suit.sample(t).expect("sample");
        let seen = deliver(&tx, &mut rx, &out);
        assert_eq!(
            seen.iter().filter(|d| **d == Disposition::Updated).count(),
            1
        );
        let s = rx.latest().expect("state");
        assert_eq!(s.sample, sample);
        let truth = suit.posture(0, t).expect("script");
        assert!((s.posture.q - truth.q).amax() < 1e-5);
        assert!((s.posture.position - truth.position).norm() < 1e-5);
        let q20 = s.joint_angles.expect("type 20 attached");
        assert!((q20 - truth.q).amax() < 1e-5);
        assert!(s.com.expect("type 24 attached").acceleration.is_some());
    }
    let st = rx.stats();
    assert_eq!(st.updates, 30);
    assert!(st.other_character > 0);
    assert_eq!(
        (st.malformed, st.late_or_duplicate, st.unmappable),
        (0, 0, 0)
    );
}

#[test]
fn split_samples_are_reassembled_per_character() {
    // Two characters split their samples; the parts of character 1 arrive
    // between those of character 0 and must not disturb its reassembly.
    let mut suit = suit(&[0, 1], Some(20));
    let mut rx = receiver(ReceiverConfig::default());
    let tx = sender();
    for k in 0..5 {
        let t = f64::from(k) * suit.period();
        let mut out = suit.sample(t).expect("sample");
        // Interleave the characters' parts: all parts 0, then all parts 1, …
        out.sort_by_key(|d| d[10] & 0x7f);
        let pending = deliver(&tx, &mut rx, &out)
            .iter()
            .filter(|d| **d == Disposition::Pending)
            .count();
        // Character 0 (gloves): 63 items in parts of 20, four parts, three
        // of them pending; character 1's parts are dropped unassembled.
        assert_eq!(pending, 3);
        let truth = suit.posture(0, t).expect("script");
        assert!((rx.latest().expect("state").posture.q - truth.q).amax() < 1e-5);
    }
    assert_eq!(rx.stats().updates, 5);
}

#[test]
fn faults_never_yield_wrong_or_older_states() {
    let mut suit = suit(&[0], None);
    let mut rx = receiver(ReceiverConfig::default());
    let tx = sender();
    let mut link: Link = Link::new(Faults {
        loss: 0.1,
        duplicate: 0.15,
        reorder: 0.15,
        truncate: 0.1,
        seed: 7,
        ..Faults::default()
    });
    let mut last = None;
    for k in 0..120 {
        let t = f64::from(k) * suit.period();
        let at = ergo_core::time::Instant::from_micros((t * 1e6).round() as u64);
        for d in suit.sample(t).expect("sample") {
            link.send(at, d);
        }
        let out: Vec<_> = std::iter::from_fn(|| link.recv(at)).collect();
        deliver(&tx, &mut rx, &out);
        if let Some(s) = rx.latest() {
            if let Some(prev) = last {
                assert!(
                    s.sample >= prev,
                    "state went back from {prev} to {}",
                    s.sample
                );
            }
            last = Some(s.sample);
            let truth = suit
                .posture(0, f64::from(s.sample) * suit.period())
                .expect("script");
            assert!((s.posture.q - truth.q).amax() < 1e-5, "sample {}", s.sample);
            if let Some(q20) = s.joint_angles {
                assert!((q20 - truth.q).amax() < 1e-5);
            }
        }
    }
    let f = link.counts();
    assert!(
        f.lost > 0 && f.duplicated > 0 && f.reordered > 0 && f.truncated > 0,
        "{f:?}"
    );
    let st = rx.stats();
    assert!(st.malformed > 0, "{st:?}");
    assert!(st.late_or_duplicate > 0, "{st:?}");
    assert!(st.updates > 60 && st.updates < 120, "{st:?}");
}

#[test]
fn a_stalled_stream_is_not_fresh_and_a_reset_counter_resyncs() {
    let from: SocketAddr = "127.0.0.1:9763".parse().expect("addr");
    let mut rx = receiver(ReceiverConfig::default());
    let mut suit = suit(&[0], None);
    let start = Instant::now();
    for k in 0..50 {
        let t = f64::from(k) * suit.period();
        for d in suit.sample(t).expect("sample") {
            rx.handle(&d, from, start + Duration::from_secs_f64(t));
        }
    }
    let s = *rx.latest().expect("state");
    assert_eq!(s.sample, 49);
    let limit = Duration::from_millis(50);
    assert!(
        rx.fresh(limit, s.received + Duration::from_millis(20))
            .is_some()
    );
    assert!(
        rx.fresh(limit, s.received + Duration::from_millis(80))
            .is_none()
    );
    // A new MVN session restarts the counter at 0: refused while the old
    // stream is recent, accepted after `resync_after` of silence.
    let mut restarted = self::suit(&[0], None);
    let d = restarted.sample(0.0).expect("sample");
    let soon = s.received + Duration::from_millis(100);
    assert!(
        d.iter()
            .all(|x| rx.handle(x, from, soon) != Disposition::Updated)
    );
    assert_eq!(rx.latest().expect("state").sample, 49);
    let later = s.received + Duration::from_secs(2);
    let d = restarted.sample(restarted.period()).expect("sample");
    let updated = d
        .iter()
        .filter(|x| rx.handle(x, from, later) == Disposition::Updated)
        .count();
    assert_eq!(updated, 1);
    assert_eq!(rx.latest().expect("state").sample, 1);
}

#[test]
fn other_sources_are_ignored() {
    let mut rx = receiver(ReceiverConfig {
        source: Some("10.0.0.1".parse().expect("ip")),
        ..ReceiverConfig::default()
    });
    let mut suit = suit(&[0], None);
    let out = suit.sample(0.0).expect("sample");
    let seen = deliver(&sender(), &mut rx, &out);
    assert!(seen.iter().all(|d| *d == Disposition::Dropped));
    assert_eq!(rx.stats().wrong_source, out.len() as u64);
    assert!(rx.latest().is_none());
}

#[test]
fn the_real_time_streamer_feeds_the_receiver() {
    use ergo_hal_sim::suit::Streamer;
    let mut rx = receiver(ReceiverConfig::default());
    let streamer = Streamer::start(
        suit(&[0], None),
        Faults::default(),
        rx.local_addr().expect("addr"),
    )
    .expect("streamer");
    let deadline = Instant::now() + Duration::from_secs(20);
    let mut samples = Vec::new();
    while samples.len() < 10 && Instant::now() < deadline {
        if rx.poll(Duration::from_millis(200)).expect("poll") == Some(Disposition::Updated) {
            samples.push(rx.latest().expect("state").sample);
        }
    }
    streamer.stop().expect("streamer ended cleanly");
    assert_eq!(samples.len(), 10, "only {samples:?} within 20 s");
    assert!(samples.windows(2).all(|w| w[1] > w[0]), "{samples:?}");
}
