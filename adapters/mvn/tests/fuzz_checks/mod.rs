//! The checks behind the cargo-fuzz targets `mvn_parse` and
//! `mvn_reassembly` (`fuzz/fuzz_targets/`), shared with the stable replay of
//! their corpora (`tests/fuzz_corpus.rs`). Plain std Rust, no libfuzzer.

use ergo_mvn::reassembly::{Outcome, Reassembler, split};
use ergo_mvn::{DatagramCounter, Header, Message, MessageType, QuatPose};

/// Any bytes: parsing never panics; what parses re-emits to a datagram
/// that parses to the same message, with `buffer_len` bytes.
pub(crate) fn parse(data: &[u8]) {
    let Ok(m) = Message::parse(data) else {
        return;
    };
    let mut out = vec![0u8; m.buffer_len()];
    let n = m.emit(&mut out).expect("emit into buffer_len bytes");
    assert_eq!(n, out.len());
    let again = Message::parse(&out).expect("re-parse");
    assert_eq!(again, m);
}

/// Even first byte: the rest is records (`u16` length, bytes) pushed into a
/// reassembler; nothing panics and every complete sample parses as a
/// header. Odd first byte: a valid 02 sample built from the bytes, split
/// and delivered in a fuzzed order, joins back to the original exactly.
pub(crate) fn reassembly(data: &[u8]) {
    match data.split_first() {
        Some((mode, rest)) if mode & 1 == 0 => records(rest),
        Some((_, rest)) => split_and_join(rest),
        None => {}
    }
}

fn records(mut data: &[u8]) {
    let mut buf = [0u8; 4096];
    let mut r = Reassembler::new(&mut buf[..]);
    for _ in 0..64 {
        let [hi, lo, rest @ ..] = data else {
            return;
        };
        let len = usize::from(u16::from_be_bytes([*hi, *lo])).min(rest.len());
        let (d, tail) = rest.split_at(len);
        data = tail;
        if let Ok(Outcome::Complete(whole)) = r.push(d) {
            ergo_mvn::Datagram::new_checked(whole).expect("a complete sample is a valid datagram");
            let _ = Message::parse(whole);
        }
    }
}

fn split_and_join(data: &[u8]) {
    let [n, per, character, order @ ..] = data else {
        return;
    };
    let n = usize::from(*n % 64) + 1;
    let items: Vec<QuatPose> = (0..n)
        .map(|i| QuatPose {
            segment: i as i32 + 1,
            position: [i as f32, f32::from(*per), 0.5],
            orientation: [1.0, 0.0, 0.0, 0.0],
        })
        .collect();
    let h = Header {
        message_type: MessageType::PoseQuaternion,
        sample_counter: u32::from(*per) * 1000,
        datagram_counter: DatagramCounter::SINGLE,
        item_count: 0,
        time_code: 5,
        character_id: *character,
        body_segments: 23,
        props: 0,
        fingers: 0,
    };
    let mut whole = vec![0u8; 24 + 32 * n];
    Message::emit_items(&h, &items, &mut whole).expect("emit");
    let mut parts = Vec::new();
    let mut scratch = [0u8; 4096];
    split(&whole, (*per % 32).max(1), &mut scratch, |p| {
        parts.push(p.to_vec())
    })
    .expect("split");
    // A permutation of the parts from the fuzz bytes.
    for (i, b) in order.iter().enumerate().take(parts.len() * 2) {
        let (a, c) = (i % parts.len(), usize::from(*b) % parts.len());
        parts.swap(a, c);
    }
    let mut buf = [0u8; 4096];
    let mut r = Reassembler::new(&mut buf[..]);
    let mut joined = None;
    for p in &parts {
        match r.push(p).expect("valid part") {
            Outcome::Complete(d) => joined = Some(d.to_vec()),
            Outcome::Pending => assert!(joined.is_none(), "parts after completion"),
        }
    }
    assert_eq!(joined.as_deref(), Some(&whole[..]));
}
