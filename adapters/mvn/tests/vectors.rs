//! The fact sheet's synthetic vectors (§12, decoded identically by an
//! independent parser written by an Xsens engineer) and its published sizes
//! and layouts (§2–§4), plus one test per error variant.

// Decoding is bit-exact: the expected floats are the exact values the bytes encode.
#![allow(clippy::float_cmp)]

use ergo_mvn::{
    AngularKinematics, Body, CenterOfMass, ComMotion, DatagramCounter, Error, EulerPose,
    HEADER_LEN, Header, Item, JointAngle, LinearKinematics, Message, MessageType, QuatPose,
    TimeCode, TrackerKinematics,
};

fn hex(s: &str) -> Vec<u8> {
    let s: String = s.chars().filter(char::is_ascii_hexdigit).collect();
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&s[i..i + 2], 16).expect("hex"))
        .collect()
}

/// Appends `n` zero items whose first word is the next ID (1-based).
fn pad_items(mut d: Vec<u8>, size: usize, total: usize) -> Vec<u8> {
    let have = (d.len() - HEADER_LEN) / size;
    for k in have..total {
        let mut item = vec![0u8; size];
        item[..4].copy_from_slice(&(k as i32 + 1).to_be_bytes());
        d.extend_from_slice(&item);
    }
    d
}

fn close(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn type_02_vector() {
    let d = hex(
        "4d58545030320000000780170000 03e8 00170000 0000 02e0 | 00000001 3f900000 bfa00000 3f820000 3f7fc1a0 3c3f003d 3cbf003d 3d0f402e",
    );
    let d = pad_items(d, 32, 23);
    assert_eq!(d.len(), 24 + 736);
    let m = Message::parse(&d).expect("parse");
    let h = m.header;
    assert_eq!(h.message_type, MessageType::PoseQuaternion);
    assert_eq!(h.sample_counter, 7);
    assert_eq!(h.datagram_counter, DatagramCounter::SINGLE);
    assert_eq!(h.item_count, 23);
    assert_eq!(h.time_code, 1000);
    assert_eq!(
        (h.character_id, h.body_segments, h.props, h.fingers),
        (0, 23, 0, 0)
    );
    let Body::PoseQuaternion(mut items) = m.body.clone() else {
        panic!("not 02")
    };
    assert_eq!(items.len(), 23);
    let first = items.next().expect("item");
    assert_eq!(first.segment, 1);
    assert_eq!(first.position, [1.125, -1.25, 1.015625]);
    let q = first.orientation;
    for (got, want) in q.iter().zip([0.99905, 0.01166, 0.02332, 0.03497]) {
        assert!(close(*got, want, 1e-5), "{q:?}");
    }
    let norm: f32 = q.iter().map(|x| x * x).sum();
    assert!(close(norm, 1.0, 1e-5));
    let mut out = vec![0; d.len()];
    assert_eq!(m.emit(&mut out), Ok(d.len()));
    assert_eq!(out, d);
}

#[test]
fn gloves_header_vector() {
    // "… 80 3f … 00 17 00 28 00 00 07 e0": 63 items, 40 fingers, payload 2016.
    let d = hex("4d58545030320000000780 3f 000003e8 00 17 00 28 0000 07e0");
    let d = pad_items(d, 32, 63);
    assert_eq!(d.len(), 2040);
    let m = Message::parse(&d).expect("parse");
    assert_eq!((m.header.item_count, m.header.fingers), (63, 40));
    let Body::PoseQuaternion(items) = m.body else {
        panic!("not 02")
    };
    assert_eq!(items.len(), 63);
}

#[test]
fn type_20_vector() {
    let d = hex(
        "4d585450323000000007801c000003e800170000000002 30 | 00000102 00000201 3f000000 be800000 00000000",
    );
    let d = pad_items(d, 20, 28);
    assert_eq!(d.len(), 584);
    let m = Message::parse(&d).expect("parse");
    assert_eq!(m.header.item_count, 28);
    let Body::JointAngles(mut j) = m.body else {
        panic!("not 20")
    };
    let first = j.next().expect("joint");
    assert_eq!(
        first,
        JointAngle {
            parent: 258,
            child: 513,
            angles_deg: [0.5, -0.25, 0.0]
        }
    );
}

#[test]
fn type_24_vector() {
    let d = hex(
        "4d58545032340000000780010000 03e8 00170000 0000 0024 3c23d70a 3ca3d70a 3f733333 3dcccccd 3e4ccccd 3e99999a 3f800000 40000000 40400000",
    );
    let m = Message::parse(&d).expect("parse");
    let Body::CenterOfMass(c) = m.body else {
        panic!("not 24")
    };
    assert_eq!(
        c,
        CenterOfMass {
            position: [0.01, 0.02, 0.95],
            motion: Some(ComMotion {
                velocity: [0.1, 0.2, 0.3],
                acceleration: [1.0, 2.0, 3.0]
            })
        }
    );
    let mut out = vec![0; d.len()];
    assert_eq!(m.emit(&mut out), Ok(d.len()));
    assert_eq!(out, d);
}

#[test]
fn type_24_legacy_12_bytes() {
    let mut d =
        hex("4d58545032340000000780010000 03e8 00170000 0000 000c 3c23d70a 3ca3d70a 3f733333");
    let m = Message::parse(&d).expect("parse");
    let Body::CenterOfMass(c) = m.body else {
        panic!("not 24")
    };
    assert_eq!((c.position, c.motion), ([0.01, 0.02, 0.95], None));
    d.truncate(d.len() - 4);
    d[23] = 8;
    assert_eq!(
        Message::parse(&d).err(),
        Some(Error::BadPayloadLength { len: 8 })
    );
}

#[test]
fn type_25_vector() {
    let d = hex(
        "4d58545032350000000780010000 03e8 00170000 0000 0010 0000000c 31323a33343a35362e373839",
    );
    let m = Message::parse(&d).expect("parse");
    let Body::TimeCode(t) = m.body else {
        panic!("not 25")
    };
    assert_eq!(t, TimeCode::new(12, 34, 56, 789).expect("valid"));
    assert_eq!(t.to_millis(), ((12 * 60 + 34) * 60 + 56) * 1000 + 789);
    let mut out = vec![0; d.len()];
    assert_eq!(m.emit(&mut out), Ok(d.len()));
    assert_eq!(out, d);
    // The specification's bare 12-byte form is accepted too (D3).
    let bare = hex("4d58545032350000000780010000 03e8 00170000 0000 000c 31323a33343a35362e373839");
    assert!(matches!(Message::parse(&bare).map(|m| m.body), Ok(Body::TimeCode(x)) if x == t));
    let bad = hex("4d58545032350000000780010000 03e8 00170000 0000 000c 32353a33343a35362e373839");
    assert_eq!(Message::parse(&bad).err(), Some(Error::BadTimeCode));
}

fn header(t: MessageType) -> Header {
    Header {
        message_type: t,
        sample_counter: 7,
        datagram_counter: DatagramCounter::SINGLE,
        item_count: 0,
        time_code: 1000,
        character_id: 0,
        body_segments: 23,
        props: 0,
        fingers: 0,
    }
}

fn emitted_len<I: Item + Default>(n: usize) -> usize {
    let items = vec![I::default(); n];
    let mut buf = [0u8; 4096];
    Message::emit_items(&header(I::TYPE), &items, &mut buf).expect("emit")
}

#[test]
fn published_datagram_sizes() {
    assert_eq!(emitted_len::<TrackerKinematics>(17), 1180);
    assert_eq!(emitted_len::<LinearKinematics>(23), 944);
    assert_eq!(emitted_len::<AngularKinematics>(23), 1036);
    assert_eq!(emitted_len::<EulerPose>(23), 668);
    assert_eq!(emitted_len::<QuatPose>(63), 2040);
    assert_eq!(emitted_len::<JointAngle>(28), 584);
    // §1: the largest fixed-layout case, 67 angular items.
    assert_eq!(emitted_len::<AngularKinematics>(67), 2972);
}

fn base_02() -> Vec<u8> {
    let items = vec![QuatPose::default(); 23];
    let mut buf = vec![0u8; 24 + 736];
    Message::emit_items(&header(MessageType::PoseQuaternion), &items, &mut buf).expect("emit");
    buf
}

#[test]
fn errors_name_the_fault() {
    let d = base_02();
    assert_eq!(
        Message::parse(&d[..10]).err(),
        Some(Error::TooShort { len: 10 })
    );
    let mut bad = d.clone();
    bad[0] = b'X';
    assert_eq!(Message::parse(&bad).err(), Some(Error::BadMagic));
    assert_eq!(
        Message::parse(&d[..700]).err(),
        Some(Error::Truncated {
            declared: 736,
            available: 676
        })
    );
    let mut long = d.clone();
    long.extend_from_slice(&[0; 8]);
    assert_eq!(
        Message::parse(&long).err(),
        Some(Error::PayloadSizeMismatch {
            declared: 736,
            actual: 744
        })
    );
    let mut count = d.clone();
    count[11] = 22;
    assert_eq!(
        Message::parse(&count).err(),
        Some(Error::ItemCount {
            count: 22,
            item_size: 32,
            payload: 736
        })
    );
    let mut nan = d.clone();
    let at = HEADER_LEN + 5 * 32 + 16;
    nan[at..at + 4].copy_from_slice(&f32::NAN.to_be_bytes());
    assert_eq!(
        Message::parse(&nan).err(),
        Some(Error::NonFinite {
            offset: 5 * 32 + 16
        })
    );
    let mut inf = d;
    inf[HEADER_LEN + 4..HEADER_LEN + 8].copy_from_slice(&f32::INFINITY.to_be_bytes());
    assert_eq!(
        Message::parse(&inf).err(),
        Some(Error::NonFinite { offset: 4 })
    );
}

#[test]
fn unknown_types_are_skipped_by_payload_size() {
    let mut d = hex("4d58545030350000000780010000 03e8 00170000 0000 0003 010203");
    let m = Message::parse(&d).expect("parse");
    assert_eq!(m.header.message_type, MessageType::Unknown(*b"05"));
    assert!(matches!(m.body, Body::Unknown(p) if p == [1, 2, 3]));
    d[4] = 0xff;
    assert!(Message::parse(&d).is_ok());
}

#[test]
fn legacy_zero_payload_size_uses_the_datagram_length() {
    let mut d = base_02();
    d[22] = 0;
    d[23] = 0;
    let m = Message::parse(&d).expect("parse");
    assert!(matches!(m.body, Body::PoseQuaternion(i) if i.len() == 23));
}

#[test]
fn emit_refuses_small_buffers() {
    let mut buf = [0u8; 100];
    assert_eq!(
        Message::emit_items(
            &header(MessageType::PoseQuaternion),
            &[QuatPose::default(); 23],
            &mut buf
        ),
        Err(Error::BufferTooSmall {
            needed: 760,
            available: 100
        })
    );
    assert_eq!(
        Message::emit_items(
            &header(MessageType::JointAngles),
            &vec![JointAngle::default(); 256],
            &mut [0; 9000]
        ),
        Err(Error::TooLarge)
    );
}

#[test]
fn meta_data_tags() {
    // §4.5: tags in any order, unknown ones skipped, values may contain ':'.
    let text = "color:FF8000\nfuture:a:b\nname:Worker 1\nxmid:0012ABCD\n";
    let mut d = hex("4d58545031320000000780010000 03e8 00170000 0000");
    d.extend_from_slice(&((4 + text.len()) as u16).to_be_bytes());
    d.extend_from_slice(&(text.len() as i32).to_be_bytes());
    d.extend_from_slice(text.as_bytes());
    let m = Message::parse(&d).expect("parse");
    let Body::MetaData(meta) = m.body else {
        panic!("not 12")
    };
    assert_eq!(meta.name(), Some("Worker 1"));
    assert_eq!(meta.color(), Some([0xff, 0x80, 0x00]));
    assert_eq!(meta.xmid(), Some(0x0012_abcd));
    assert_eq!(meta.get("future"), Some("a:b"));
    // A length prefix that disagrees with the payload is a bad string.
    d[27] += 1;
    assert_eq!(
        Message::parse(&d).err(),
        Some(Error::BadString { offset: 0 })
    );
}

fn scaling_datagram(payload: &[u8]) -> Vec<u8> {
    let mut d = hex("4d58545031330000000780010000 03e8 00170000 0000");
    d.extend_from_slice(&(payload.len() as u16).to_be_bytes());
    d.extend_from_slice(payload);
    d
}

fn name(s: &str) -> Vec<u8> {
    let mut v = (s.len() as i32).to_be_bytes().to_vec();
    v.extend_from_slice(s.as_bytes());
    v
}

fn floats(v: [f32; 3]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_be_bytes()).collect()
}

#[test]
fn scaling_forms() {
    use ergo_mvn::Scaling;
    // First packet: S = 1 segment, then P = 0 (written).
    let mut seg = 1i32.to_be_bytes().to_vec();
    seg.extend(name("Pelvis"));
    seg.extend(floats([0.0, 0.0, 0.95]));
    let mut with_p = seg.clone();
    with_p.extend(0i32.to_be_bytes());
    // The same without the point count (S3 reads P only when S == 0).
    for payload in [&with_p, &seg] {
        let d = scaling_datagram(payload);
        let m = Message::parse(&d).expect("parse");
        let Body::Scaling(s) = m.body else {
            panic!("not 13")
        };
        assert_eq!((s.segment_count(), s.point_count()), (1, 0));
        let first = s.segment(0).expect("segment");
        assert_eq!((first.name, first.origin), ("Pelvis", [0.0, 0.0, 0.95]));
    }
    // A points packet: S = 0, P = 2, the second with a negative point ID ends the list.
    let mut pts = 0i32.to_be_bytes().to_vec();
    pts.extend(2i32.to_be_bytes());
    for (segment, point, label) in [(1i16, 3i16, "pHipR"), (1, -1, "end")] {
        pts.extend(segment.to_be_bytes());
        pts.extend(point.to_be_bytes());
        pts.extend(name(label));
        pts.extend(7u32.to_be_bytes());
        pts.extend(floats([0.1, -0.1, 0.0]));
    }
    pts.extend([0xde, 0xad]);
    let d = scaling_datagram(&pts);
    let m = Message::parse(&d).expect("parse");
    let Body::Scaling(s) = m.body else {
        panic!("not 13")
    };
    assert_eq!(s.point_count(), 1);
    let p = s.point(0).expect("point");
    assert_eq!((p.segment, p.point, p.name, p.flags), (1, 3, "pHipR", 7));
    assert!(matches!(
        Scaling::parse(&[0, 0, 0, 1]),
        Err(Error::BadString { offset: 4 })
    ));
    assert!(matches!(
        Scaling::parse(&[0xff, 0, 0, 1]),
        Err(Error::BadCount { offset: 0 })
    ));
}

#[test]
fn segment_ids_with_props_and_fingers() {
    use ergo_mvn::segments::{Segment, SegmentKind};
    // §5 and D9: props 24…23+P, left fingers 24+P…43+P, right 44+P…63+P.
    assert_eq!(
        SegmentKind::classify(1, 0),
        Some(SegmentKind::Body(Segment::Pelvis))
    );
    assert_eq!(
        SegmentKind::classify(23, 4),
        Some(SegmentKind::Body(Segment::LeftToe))
    );
    assert_eq!(
        SegmentKind::classify(24, 0),
        Some(SegmentKind::LeftFinger(0))
    );
    assert_eq!(
        SegmentKind::classify(43, 0),
        Some(SegmentKind::LeftFinger(19))
    );
    assert_eq!(
        SegmentKind::classify(44, 0),
        Some(SegmentKind::RightFinger(0))
    );
    assert_eq!(SegmentKind::classify(24, 1), Some(SegmentKind::Prop(0)));
    assert_eq!(
        SegmentKind::classify(25, 1),
        Some(SegmentKind::LeftFinger(0))
    );
    assert_eq!(
        SegmentKind::classify(64, 1),
        Some(SegmentKind::RightFinger(19))
    );
    assert_eq!(SegmentKind::classify(65, 1), None);
    assert_eq!(SegmentKind::classify(0, 0), None);
    for props in 0..=4 {
        for id in 1..=63 + i32::from(props) {
            let k = SegmentKind::classify(id, props).expect("in range");
            assert_eq!(k.id(props), id);
        }
    }
}
