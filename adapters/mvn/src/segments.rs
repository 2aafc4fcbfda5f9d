//! Segment IDs (fact sheet §5) and the joint list of type 20 (§6).

/// Number of body segments in an MVN stream.
pub const BODY_SEGMENTS: usize = 23;
/// Number of finger segments when gloves are worn (both hands).
pub const FINGER_SEGMENTS: usize = 40;
/// Largest number of props.
pub const MAX_PROPS: usize = 4;

/// A body segment; its wire ID is `index + 1` (§5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
#[allow(missing_docs)] // the names are the segments' names
pub enum Segment {
    Pelvis = 1,
    L5,
    L3,
    T12,
    T8,
    Neck,
    Head,
    RightShoulder,
    RightUpperArm,
    RightForearm,
    RightHand,
    LeftShoulder,
    LeftUpperArm,
    LeftForearm,
    LeftHand,
    RightUpperLeg,
    RightLowerLeg,
    RightFoot,
    RightToe,
    LeftUpperLeg,
    LeftLowerLeg,
    LeftFoot,
    LeftToe,
}

impl Segment {
    /// All body segments in ID order.
    pub const ALL: [Segment; BODY_SEGMENTS] = [
        Segment::Pelvis,
        Segment::L5,
        Segment::L3,
        Segment::T12,
        Segment::T8,
        Segment::Neck,
        Segment::Head,
        Segment::RightShoulder,
        Segment::RightUpperArm,
        Segment::RightForearm,
        Segment::RightHand,
        Segment::LeftShoulder,
        Segment::LeftUpperArm,
        Segment::LeftForearm,
        Segment::LeftHand,
        Segment::RightUpperLeg,
        Segment::RightLowerLeg,
        Segment::RightFoot,
        Segment::RightToe,
        Segment::LeftUpperLeg,
        Segment::LeftLowerLeg,
        Segment::LeftFoot,
        Segment::LeftToe,
    ];

    /// The wire ID (1–23).
    pub const fn id(self) -> i32 {
        self as i32
    }

    /// The 0-based index (`id − 1`).
    pub const fn index(self) -> usize {
        self as usize - 1
    }

    /// The body segment with wire ID `id`.
    pub fn from_id(id: i32) -> Option<Self> {
        let i = usize::try_from(id.checked_sub(1)?).ok()?;
        Self::ALL.get(i).copied()
    }
}

/// What a pose-item ID denotes, given the header's prop count (§5).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SegmentKind {
    /// A body segment.
    Body(Segment),
    /// Prop `n` (0-based): ID `24 + n`.
    Prop(u8),
    /// A finger segment of the left hand, offset 0–19 from its carpus.
    LeftFinger(u8),
    /// A finger segment of the right hand, offset 0–19 from its carpus.
    RightFinger(u8),
}

impl SegmentKind {
    /// Classifies an item ID: props are `24 … 23 + P`, left fingers
    /// `24 + P … 43 + P`, right fingers `44 + P … 63 + P` (the spec/peer
    /// rule of disagreement D9). `None` for IDs outside these ranges.
    pub fn classify(id: i32, props: u8) -> Option<Self> {
        if let Some(s) = Segment::from_id(id) {
            return Some(SegmentKind::Body(s));
        }
        let p = i32::from(props);
        let off = id.checked_sub(24)?;
        let finger = |o: i32| u8::try_from(o).ok();
        match off {
            o if o < 0 => None,
            o if o < p => Some(SegmentKind::Prop(finger(o)?)),
            o if o < p + 20 => Some(SegmentKind::LeftFinger(finger(o - p)?)),
            o if o < p + 40 => Some(SegmentKind::RightFinger(finger(o - p - 20)?)),
            _ => None,
        }
    }

    /// The wire ID of this item with `props` props present.
    pub fn id(self, props: u8) -> i32 {
        let p = i32::from(props);
        match self {
            SegmentKind::Body(s) => s.id(),
            SegmentKind::Prop(n) => 24 + i32::from(n),
            SegmentKind::LeftFinger(n) => 24 + p + i32::from(n),
            SegmentKind::RightFinger(n) => 44 + p + i32::from(n),
        }
    }
}

/// Number of joints in a full-body type-20 datagram: 22 anatomical and 6 ergonomic.
pub const JOINTS: usize = 28;

/// The type-20 joints in wire order (§6): name, parent point ID, child point
/// ID (`256 × segment + local point`). Entries 25 (`Pelvis_T8`) and 27
/// (`Vertical_T8`) have the same IDs, so joints are identified by their
/// position in the datagram, not by their IDs.
pub const JOINT_TABLE: [(&str, i32, i32); JOINTS] = [
    ("L5S1", 258, 513),
    ("L4L3", 514, 769),
    ("L1T12", 770, 1025),
    ("T9T8", 1026, 1281),
    ("T1C7", 1282, 1537),
    ("C1Head", 1538, 1793),
    ("RightT4Shoulder", 1283, 2049),
    ("RightShoulder", 2050, 2305),
    ("RightElbow", 2306, 2561),
    ("RightWrist", 2562, 2817),
    ("LeftT4Shoulder", 1284, 3073),
    ("LeftShoulder", 3074, 3329),
    ("LeftElbow", 3330, 3585),
    ("LeftWrist", 3586, 3841),
    ("RightHip", 259, 4097),
    ("RightKnee", 4098, 4353),
    ("RightAnkle", 4354, 4609),
    ("RightBallFoot", 4610, 4865),
    ("LeftHip", 260, 5121),
    ("LeftKnee", 5122, 5377),
    ("LeftAnkle", 5378, 5633),
    ("LeftBallFoot", 5634, 5889),
    ("T8_Head", 1280, 1792),
    ("T8_LeftUpperArm", 1280, 3328),
    ("T8_RightUpperArm", 1280, 2304),
    ("Pelvis_T8", 256, 1280),
    ("Vertical_Pelvis", 256, 256),
    ("Vertical_T8", 256, 1280),
];

/// Wire-order index of a type-20 joint.
#[allow(missing_docs)]
pub mod joint {
    pub const RIGHT_ELBOW: usize = 8;
    pub const LEFT_ELBOW: usize = 12;
    pub const RIGHT_HIP: usize = 14;
    pub const RIGHT_KNEE: usize = 15;
    pub const RIGHT_ANKLE: usize = 16;
    pub const LEFT_HIP: usize = 18;
    pub const LEFT_KNEE: usize = 19;
    pub const LEFT_ANKLE: usize = 20;
    pub const T8_LEFT_UPPER_ARM: usize = 23;
    pub const T8_RIGHT_UPPER_ARM: usize = 24;
    pub const PELVIS_T8: usize = 25;
}
