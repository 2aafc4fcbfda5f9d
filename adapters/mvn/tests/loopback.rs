//! The simulated suit streams over UDP on 127.0.0.1 to the receiver (or
//! straight into the session, with the test's timestamps): body states
//! arrive, match the script, and faults (loss, duplication, reordering,
//! truncation, a stall, a counter reset, other characters, other sources,
//! split samples) lead to the documented behaviour.
//!
//! The suit is stepped sample by sample and the receiver reads until it has
//! seen every datagram sent (or a generous timeout passes), so nothing here
//! depends on the machine's speed.

use std::net::{IpAddr, UdpSocket};
use std::time::{Duration, Instant};

use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_core::body::presets::whole_body;
use ergo_core::time;
use ergo_hal_sim::faults::Faults;
use ergo_hal_sim::link::Link;
use ergo_hal_sim::suit::{Character, Suit, SuitConfig, scripts};
use ergo_mvn::mapping::Mapping;
use ergo_mvn::receiver::Receiver;
use ergo_mvn::session::{Disposition, Session, SessionConfig};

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

fn mapping() -> Mapping<f64, J> {
    let model = whole_body::model(&anthropometry()).expect("model");
    Mapping::whole_body(&model).expect("mapping")
}

fn receiver(config: SessionConfig) -> Receiver<f64, Mapping<f64, J>> {
    let socket = UdpSocket::bind("127.0.0.1:0").expect("bind");
    Receiver::with_socket(socket, config, mapping(), Instant::now())
}

/// Sends `datagrams` and lets the receiver read until it has handled as
/// many (or 10 s pass).
fn deliver(
    tx: &UdpSocket,
    rx: &mut Receiver<f64, Mapping<f64, J>>,
    datagrams: &[Vec<u8>],
) -> Vec<Disposition> {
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
    let mut rx = receiver(SessionConfig::default());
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
        let s = rx.session().latest().expect("state");
        assert_eq!(s.sample, sample);
        let truth = suit.posture(0, t).expect("script");
        assert!((s.posture.q - truth.q).amax() < 1e-5);
        assert!((s.posture.position - truth.position).norm() < 1e-5);
        let q20 = s.joint_angles.expect("type 20 attached");
        assert!((q20 - truth.q).amax() < 1e-5);
        assert!(s.com.expect("type 24 attached").acceleration.is_some());
    }
    let st = rx.session().stats();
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
    let mut rx = receiver(SessionConfig::default());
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
        assert!((rx.session().latest().expect("state").posture.q - truth.q).amax() < 1e-5);
    }
    assert_eq!(rx.session().stats().updates, 5);
}

#[test]
fn faults_never_yield_wrong_or_older_states() {
    let mut suit = suit(&[0], None);
    let mut rx = receiver(SessionConfig::default());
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
        if let Some(s) = rx.session().latest() {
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
    let st = rx.session().stats();
    assert!(st.malformed > 0, "{st:?}");
    assert!(st.late_or_duplicate > 0, "{st:?}");
    assert!(st.updates > 60 && st.updates < 120, "{st:?}");
}

#[test]
fn a_stalled_stream_is_not_fresh_and_a_reset_counter_resyncs() {
    let from: Option<IpAddr> = Some([127, 0, 0, 1].into());
    let mut rx = Session::new(SessionConfig::default(), mapping(), vec![0u8; 4096]);
    let mut suit = suit(&[0], None);
    let at = |t: f64| time::Instant::from_micros((t * 1e6).round() as u64);
    for k in 0..50 {
        let t = f64::from(k) * suit.period();
        for d in suit.sample(t).expect("sample") {
            let _ = rx.handle(&d, from, at(t));
        }
    }
    let s = *rx.latest().expect("state");
    assert_eq!((s.sample, s.character), (49, 0));
    let limit = time::Duration::from_millis(50);
    let ms = time::Duration::from_millis;
    assert!(rx.fresh(limit, s.received + ms(20)).is_some());
    assert!(rx.fresh(limit, s.received + ms(80)).is_none());
    assert_eq!(s.age(s.received + ms(80)), ms(80));
    // A new MVN session restarts the counter at 0: refused while the old
    // stream is recent, accepted after `resync_after` of silence.
    let mut restarted = self::suit(&[0], None);
    let d = restarted.sample(0.0).expect("sample");
    let soon = s.received + ms(100);
    assert!(
        d.iter()
            .all(|x| rx.handle(x, from, soon) != Disposition::Updated)
    );
    assert_eq!(rx.latest().expect("state").sample, 49);
    let later = s.received + time::Duration::from_secs(2);
    let d = restarted.sample(restarted.period()).expect("sample");
    let updated = d
        .iter()
        .filter(|x| rx.handle(x, from, later) == Disposition::Updated)
        .count();
    assert_eq!(updated, 1);
    assert_eq!(rx.latest().expect("state").sample, 1);
}

#[test]
fn an_unknown_source_is_refused_when_one_is_configured() {
    let config = SessionConfig {
        source: Some([192, 0, 2, 7].into()),
        ..SessionConfig::default()
    };
    let mut rx = Session::new(config, mapping(), [0u8; 0]);
    let d = suit(&[0], None).sample(0.0).expect("sample");
    for x in &d {
        assert_eq!(
            rx.handle(x, None, time::Instant::ZERO),
            Disposition::Dropped
        );
    }
    assert_eq!(rx.stats().wrong_source, d.len() as u64);
    let updated = d
        .iter()
        .filter(|x| rx.handle(x, config.source, time::Instant::ZERO) == Disposition::Updated)
        .count();
    assert_eq!(updated, 1, "unsplit samples need no reassembly buffer");
}

#[test]
fn drain_takes_what_is_queued_without_waiting() {
    let mut rx = receiver(SessionConfig::default());
    let to = rx.local_addr().expect("addr");
    assert_eq!(rx.drain().expect("drain"), 0);
    let mut suit = suit(&[0], None);
    let out = suit.sample(0.0).expect("sample");
    let tx = sender();
    for d in &out {
        tx.send_to(d, to).expect("send");
    }
    // Loopback delivers in order; wait for the first, then drain the rest.
    let deadline = Instant::now() + Duration::from_secs(10);
    let mut handled = 0;
    while handled < out.len() && Instant::now() < deadline {
        handled += usize::from(rx.poll(Duration::from_millis(200)).expect("poll").is_some());
        handled += rx.drain().expect("drain");
    }
    assert_eq!(handled, out.len());
    assert_eq!(rx.session().stats().updates, 1);
    let state = rx.session().latest().expect("state");
    assert!(
        rx.session()
            .fresh(time::Duration::from_secs(60), rx.now())
            .is_some()
    );
    assert!(state.received <= rx.now());
}

#[test]
fn other_sources_are_ignored() {
    let mut rx = receiver(SessionConfig {
        source: Some("10.0.0.1".parse().expect("ip")),
        ..SessionConfig::default()
    });
    let mut suit = suit(&[0], None);
    let out = suit.sample(0.0).expect("sample");
    let seen = deliver(&sender(), &mut rx, &out);
    assert!(seen.iter().all(|d| *d == Disposition::Dropped));
    assert_eq!(rx.session().stats().wrong_source, out.len() as u64);
    assert!(rx.session().latest().is_none());
}

#[test]
fn the_real_time_streamer_feeds_the_receiver() {
    use ergo_hal_sim::suit::Streamer;
    let mut rx = receiver(SessionConfig::default());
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
            samples.push(rx.session().latest().expect("state").sample);
        }
    }
    streamer.stop().expect("streamer ended cleanly");
    assert_eq!(samples.len(), 10, "only {samples:?} within 20 s");
    assert!(samples.windows(2).all(|w| w[1] > w[0]), "{samples:?}");
}
