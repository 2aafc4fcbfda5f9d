//! Split samples (fact sheet §1): parts numbered from 0 with the last-part
//! bit, joined in any arrival order into the unsplit datagram.

use ergo_mvn::reassembly::{Outcome, Reassembler, ReassemblyError, split};
use ergo_mvn::{DatagramCounter, Header, Message, MessageType, QuatPose};

fn gloves_sample(sample: u32, character: u8) -> Vec<u8> {
    let items: Vec<QuatPose> = (1..=63)
        .map(|id| QuatPose {
            segment: id,
            position: [id as f32 * 0.01, -0.5, 1.0],
            orientation: [1.0, 0.0, 0.0, 0.0],
        })
        .collect();
    let h = Header {
        message_type: MessageType::PoseQuaternion,
        sample_counter: sample,
        datagram_counter: DatagramCounter::SINGLE,
        item_count: 0,
        time_code: 1000 + sample,
        character_id: character,
        body_segments: 23,
        props: 0,
        fingers: 40,
    };
    let mut buf = vec![0; 2040];
    Message::emit_items(&h, &items, &mut buf).expect("emit");
    buf
}

fn parts(d: &[u8], per: u8) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    let mut scratch = [0u8; 2048];
    split(d, per, &mut scratch, |p| out.push(p.to_vec())).expect("split");
    out
}

#[test]
fn split_counters_follow_the_specification() {
    let p = parts(&gloves_sample(5, 0), 25);
    let counters: Vec<u8> = p.iter().map(|d| d[10]).collect();
    assert_eq!(counters, [0x00, 0x01, 0x82]);
    let items: Vec<u8> = p.iter().map(|d| d[11]).collect();
    assert_eq!(items, [25, 25, 13]);
    assert!(p.iter().all(|d| d[6..10] == 5u32.to_be_bytes()));
}

#[test]
fn every_arrival_order_rejoins_the_sample() {
    let whole = gloves_sample(9, 1);
    let p = parts(&whole, 16);
    assert_eq!(p.len(), 4);
    let orders = [[0, 1, 2, 3], [3, 2, 1, 0], [1, 3, 0, 2], [2, 0, 3, 1]];
    for order in orders {
        let mut buf = [0u8; 2048];
        let mut r = Reassembler::new(&mut buf);
        for (n, &k) in order.iter().enumerate() {
            let out = r.push(&p[k]).expect("part");
            if n + 1 < order.len() {
                assert_eq!(out, Outcome::Pending, "order {order:?}");
            } else {
                assert_eq!(out, Outcome::Complete(&whole[..]), "order {order:?}");
            }
        }
        assert_eq!(r.stats().joined, 1);
    }
}

#[test]
fn unsplit_datagrams_pass_through_a_sample_in_progress() {
    let p = parts(&gloves_sample(3, 0), 40);
    let other = gloves_sample(3, 2);
    let mut buf = [0u8; 2048];
    let mut r = Reassembler::new(&mut buf);
    assert_eq!(r.push(&p[0]), Ok(Outcome::Pending));
    assert_eq!(r.push(&other), Ok(Outcome::Complete(&other[..])));
    assert!(matches!(r.push(&p[1]), Ok(Outcome::Complete(_))));
}

#[test]
fn faults_are_refused_and_counted() {
    let p = parts(&gloves_sample(10, 0), 25);
    let mut buf = [0u8; 2048];
    let mut r = Reassembler::new(&mut buf);
    assert_eq!(r.push(&p[0]), Ok(Outcome::Pending));
    assert_eq!(
        r.push(&p[0]),
        Err(ReassemblyError::DuplicatePart { part: 0 })
    );
    // A part of an older sample is stale; a newer sample abandons this one.
    let old = parts(&gloves_sample(9, 0), 25);
    assert_eq!(r.push(&old[1]), Err(ReassemblyError::Stale { sample: 9 }));
    let new = parts(&gloves_sample(11, 0), 25);
    assert_eq!(r.push(&new[2]), Ok(Outcome::Pending));
    assert_eq!(r.stats().abandoned, 1);
    // A part past the last one contradicts the marker.
    let mut late = new[1].clone();
    late[10] = 0x05;
    assert_eq!(
        r.push(&late),
        Err(ReassemblyError::InconsistentLast { part: 5 })
    );
    // Truncated parts are wire errors.
    assert!(matches!(
        r.push(&new[0][..30]),
        Err(ReassemblyError::Wire(_))
    ));
    assert_eq!(r.stats().refused, 4);
    // A buffer too small for the joined sample.
    let mut small = [0u8; 1000];
    let mut r = Reassembler::new(&mut small);
    assert_eq!(r.push(&new[0]), Ok(Outcome::Pending));
    assert!(matches!(
        r.push(&new[1]),
        Err(ReassemblyError::BufferTooSmall { needed: 1624, .. })
    ));
}
