//! Ready-made body models built from an [`Anthropometry`].
//!
//! Both presets place Σ0 at the mid-point between the hip joint centres (de
//! Leva's MIDH) with x forward, y left, z up, and use the zero posture for
//! the neutral standing pose: legs straight, feet flat, arms hanging.
//! Joint angles follow the anatomical signs: flexion (shoulder, elbow, hip,
//! knee, lumbar), ankle dorsiflexion and inversion, hip adduction, shoulder
//! **abduction** (the arm raised sideways) and internal rotation (hip and
//! shoulder) positive; lumbar lateral bending and axial rotation positive to
//! the left. `tests/tests/preset_signs.rs` checks each by where it moves a
//! hand or a foot (all but inversion, which moves neither heel nor toe).
//!
//! - [`sagittal`]: the five-joint model of kim2021 §4 (ankle, knee, hip,
//!   shoulder, elbow), planar in the x–z plane, one hand and one foot.
//! - [`whole_body`]: a 23-joint 3D model: both legs (hip 3 DoF, knee,
//!   ankle 2 DoF), a 3-DoF lumbar joint, both arms (shoulder 3 DoF, elbow),
//!   two hands, two feet.
//! - [`arm`]: one arm of the whole body on its own (shoulder 3 DoF, elbow),
//!   with Σ0 at the shoulder joint centre: the arm of kim2021 §3.1 and of
//!   peternel2021 eq. 6.

use nalgebra::Vector3;

use crate::Real;
use crate::body::Side;
use crate::body::anthropometry::Anthropometry;
use crate::body::model::{BodyModel, Foot, Hand, Joint, Link, LinkId, ModelParts};
use crate::error::Error;
use crate::real;

/// Landmarks of the neutral standing pose in Σ0, shared by both presets.
struct Neutral<T> {
    a: Anthropometry<T>,
    /// Lateral offsets are dropped for the planar model.
    planar: bool,
}

/// A mass at an absolute position in the zero posture.
type PointMass<T> = (T, Vector3<T>);

impl<T: Real> Neutral<T> {
    fn new(a: &Anthropometry<T>, planar: bool) -> Result<Self, Error> {
        a.validate()?;
        Ok(Self { a: *a, planar })
    }

    fn lateral(&self, side: Side, half_spacing: T) -> T {
        if self.planar {
            T::zero()
        } else {
            side.sign::<T>() * half_spacing
        }
    }

    fn hip(&self, side: Side) -> Vector3<T> {
        Vector3::new(
            T::zero(),
            self.lateral(side, self.a.hip_half_spacing),
            T::zero(),
        )
    }
    fn knee(&self, side: Side) -> Vector3<T> {
        self.hip(side) - Vector3::z() * self.a.thigh.length
    }
    fn ankle(&self, side: Side) -> Vector3<T> {
        self.knee(side) - Vector3::z() * self.a.shank.length
    }
    fn heel(&self, side: Side) -> Vector3<T> {
        self.ankle(side) - Vector3::new(self.a.heel_to_ankle, T::zero(), self.a.ankle_height)
    }
    fn toe(&self, side: Side) -> Vector3<T> {
        self.heel(side) + Vector3::x() * self.a.foot.length
    }
    fn lumbar(&self) -> Vector3<T> {
        Vector3::z() * self.a.lower_trunk.length
    }
    fn shoulder(&self, side: Side) -> Vector3<T> {
        let z = self.a.shoulder_height - self.a.hip_height();
        Vector3::new(
            T::zero(),
            self.lateral(side, self.a.shoulder_half_spacing),
            z,
        )
    }
    fn elbow(&self, side: Side) -> Vector3<T> {
        self.shoulder(side) - Vector3::z() * self.a.upper_arm.length
    }
    fn wrist(&self, side: Side) -> Vector3<T> {
        self.elbow(side) - Vector3::z() * self.a.forearm.length
    }
    /// The grip point: the hand's centre of mass (the palm).
    fn grip(&self, side: Side) -> Vector3<T> {
        self.wrist(side) - Vector3::z() * (self.a.hand.com * self.a.hand.length)
    }

    /// A limb segment hanging down from `top`, CoM at its fraction.
    fn hanging(&self, s: &crate::body::anthropometry::Segment<T>, top: Vector3<T>) -> PointMass<T> {
        (s.mass, top - Vector3::z() * (s.com * s.length))
    }

    fn thigh(&self, side: Side) -> PointMass<T> {
        self.hanging(&self.a.thigh, self.hip(side))
    }
    fn shank(&self, side: Side) -> PointMass<T> {
        self.hanging(&self.a.shank, self.knee(side))
    }
    fn foot(&self, side: Side) -> PointMass<T> {
        let f = &self.a.foot;
        let along = Vector3::new(f.com * f.length, T::zero(), self.a.ankle_height * real(0.5));
        (f.mass, self.heel(side) + along)
    }
    fn upper_arm(&self, side: Side) -> PointMass<T> {
        self.hanging(&self.a.upper_arm, self.shoulder(side))
    }
    fn forearm(&self, side: Side) -> PointMass<T> {
        self.hanging(&self.a.forearm, self.elbow(side))
    }
    fn hand(&self, side: Side) -> PointMass<T> {
        self.hanging(&self.a.hand, self.wrist(side))
    }
    /// Lower trunk (pelvis): origin landmark OMPH at the top, MIDH at z = 0.
    fn lower_trunk(&self) -> PointMass<T> {
        self.hanging(&self.a.lower_trunk, self.lumbar())
    }
    fn middle_trunk(&self) -> PointMass<T> {
        let top = self.lumbar() + Vector3::z() * self.a.middle_trunk.length;
        self.hanging(&self.a.middle_trunk, top)
    }
    fn upper_trunk(&self) -> PointMass<T> {
        let top =
            self.lumbar() + Vector3::z() * (self.a.middle_trunk.length + self.a.upper_trunk.length);
        self.hanging(&self.a.upper_trunk, top)
    }
    /// Head: origin landmark the vertex, at stature above the sole.
    fn head(&self) -> PointMass<T> {
        let vertex = Vector3::z() * (self.a.stature - self.a.hip_height());
        self.hanging(&self.a.head, vertex)
    }

    fn foot_contact(&self, side: Side, link: LinkId, at: Vector3<T>, half_width: T) -> Foot<T> {
        Foot {
            link,
            heel: self.heel(side) - at,
            toe: self.toe(side) - at,
            half_width,
        }
    }
}

/// The combined mass and centre of mass of point masses, as a link whose
/// frame origin is at `at`.
fn lump<T: Real>(parts: &[PointMass<T>], at: Vector3<T>) -> Link<T> {
    let mass = parts.iter().fold(T::zero(), |m, p| m + p.0);
    let moment = parts.iter().fold(Vector3::zeros(), |s, p| s + p.1 * p.0);
    let com = if mass > T::zero() {
        moment / mass - at
    } else {
        Vector3::zeros()
    };
    Link { mass, com }
}

/// A joint table entry: name, parent, absolute position, axis, carried masses.
struct Entry<'a, T> {
    name: &'static str,
    parent: LinkId,
    at: Vector3<T>,
    axis: Vector3<T>,
    masses: &'a [PointMass<T>],
}

/// Turns absolute positions into parent-relative joint origins and link CoMs.
fn tree<T: Real, const N: usize>(entries: [Entry<'_, T>; N]) -> ([Joint<T>; N], [Link<T>; N]) {
    let at = |id: LinkId| match id {
        LinkId::Base => Vector3::zeros(),
        LinkId::Joint(p) => entries[p].at,
    };
    let joints = core::array::from_fn(|i| {
        let e = &entries[i];
        Joint {
            name: e.name,
            parent: e.parent,
            origin: e.at - at(e.parent),
            axis: e.axis,
        }
    });
    let links = core::array::from_fn(|i| lump(entries[i].masses, entries[i].at));
    (joints, links)
}

fn axis<T: Real>(x: f64, y: f64, z: f64) -> Vector3<T> {
    Vector3::new(real(x), real(y), real(z))
}

/// The five-joint sagittal model of kim2021 §4.
///
/// The single leg carries the mass of both legs, the arm is the operating arm
/// on `side`, and the other arm hangs rigidly from the trunk; every lateral
/// offset is zero, so the model is planar in the x–z plane. The foot's sole
/// half-width spans both feet (hip half-spacing + foot half-width).
pub mod sagittal {
    use super::*;

    /// Number of joints.
    pub const JOINTS: usize = 5;
    /// Hip flexion (axis −y).
    pub const HIP: usize = 0;
    /// Knee flexion (axis +y).
    pub const KNEE: usize = 1;
    /// Ankle dorsiflexion (axis −y).
    pub const ANKLE: usize = 2;
    /// Shoulder flexion (axis −y).
    pub const SHOULDER: usize = 3;
    /// Elbow flexion (axis −y).
    pub const ELBOW: usize = 4;

    /// Builds the model; the hand and the foot are registered on `side`.
    pub fn model<T: Real>(a: &Anthropometry<T>, side: Side) -> Result<BodyModel<T, JOINTS>, Error> {
        let n = Neutral::new(a, true)?;
        let other = match side {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        };
        let two = |p: PointMass<T>| (p.0 * real(2.0), p.1);
        let base = lump(
            &[
                n.lower_trunk(),
                n.middle_trunk(),
                n.upper_trunk(),
                n.head(),
                n.upper_arm(other),
                n.forearm(other),
                n.hand(other),
            ],
            Vector3::zeros(),
        );
        let (joints, links) = tree([
            Entry {
                name: "hip",
                parent: LinkId::Base,
                at: n.hip(side),
                axis: axis(0.0, -1.0, 0.0),
                masses: &[two(n.thigh(side))],
            },
            Entry {
                name: "knee",
                parent: LinkId::Joint(HIP),
                at: n.knee(side),
                axis: axis(0.0, 1.0, 0.0),
                masses: &[two(n.shank(side))],
            },
            Entry {
                name: "ankle",
                parent: LinkId::Joint(KNEE),
                at: n.ankle(side),
                axis: axis(0.0, -1.0, 0.0),
                masses: &[two(n.foot(side))],
            },
            Entry {
                name: "shoulder",
                parent: LinkId::Base,
                at: n.shoulder(side),
                axis: axis(0.0, -1.0, 0.0),
                masses: &[n.upper_arm(side)],
            },
            Entry {
                name: "elbow",
                parent: LinkId::Joint(SHOULDER),
                at: n.elbow(side),
                axis: axis(0.0, -1.0, 0.0),
                masses: &[n.forearm(side), n.hand(side)],
            },
        ]);
        let mut hands = [None; 2];
        hands[side.index()] = Some(Hand {
            link: LinkId::Joint(ELBOW),
            grip: n.grip(side) - n.elbow(side),
        });
        let mut feet = [None; 2];
        let half_width = a.hip_half_spacing + a.foot_half_width;
        feet[side.index()] =
            Some(n.foot_contact(side, LinkId::Joint(ANKLE), n.ankle(side), half_width));
        BodyModel::new(ModelParts {
            base,
            joints,
            links,
            hands,
            feet,
        })
    }
}

/// The 23-joint 3D whole-body model.
///
/// Links: the base is the lower trunk (pelvis); a 3-DoF lumbar joint at the
/// omphalion carries the middle and upper trunk and the head; the forearm
/// and hand form one link; the links between the axes of a multi-DoF joint
/// are massless.
pub mod whole_body {
    use super::*;

    /// Number of joints.
    pub const JOINTS: usize = 23;
    /// First joint of the right leg: hip flexion, adduction, internal
    /// rotation, knee flexion, ankle dorsiflexion, inversion.
    pub const RIGHT_LEG: usize = 0;
    /// First joint of the left leg (same order as the right).
    pub const LEFT_LEG: usize = 6;
    /// Lumbar flexion, lateral bending (left positive), axial rotation (left positive).
    pub const LUMBAR: usize = 12;
    /// First joint of the right arm: shoulder flexion, abduction, internal
    /// rotation, elbow flexion.
    pub const RIGHT_ARM: usize = 15;
    /// First joint of the left arm (same order as the right).
    pub const LEFT_ARM: usize = 19;

    const NAMES: [[&str; 6]; 2] = [
        [
            "l_hip_flexion",
            "l_hip_adduction",
            "l_hip_rotation",
            "l_knee",
            "l_ankle_dorsiflexion",
            "l_ankle_inversion",
        ],
        [
            "r_hip_flexion",
            "r_hip_adduction",
            "r_hip_rotation",
            "r_knee",
            "r_ankle_dorsiflexion",
            "r_ankle_inversion",
        ],
    ];
    const ARM_NAMES: [[&str; 4]; 2] = [
        [
            "l_shoulder_flexion",
            "l_shoulder_abduction",
            "l_shoulder_rotation",
            "l_elbow",
        ],
        [
            "r_shoulder_flexion",
            "r_shoulder_abduction",
            "r_shoulder_rotation",
            "r_elbow",
        ],
    ];

    /// Builds the model.
    pub fn model<T: Real>(a: &Anthropometry<T>) -> Result<BodyModel<T, JOINTS>, Error> {
        let n = Neutral::new(a, false)?;
        let none: &[PointMass<T>] = &[];
        let [rt, rs, rf] = [
            n.thigh(Side::Right),
            n.shank(Side::Right),
            n.foot(Side::Right),
        ];
        let [lt, ls, lf] = [n.thigh(Side::Left), n.shank(Side::Left), n.foot(Side::Left)];
        let trunk = [n.middle_trunk(), n.upper_trunk(), n.head()];
        let [rua, rfa, rh] = [
            n.upper_arm(Side::Right),
            n.forearm(Side::Right),
            n.hand(Side::Right),
        ];
        let [lua, lfa, lh] = [
            n.upper_arm(Side::Left),
            n.forearm(Side::Left),
            n.hand(Side::Left),
        ];
        let masses: [[&[PointMass<T>]; 6]; 2] = [
            [none, none, &[lt], &[ls], none, &[lf]],
            [none, none, &[rt], &[rs], none, &[rf]],
        ];
        let arm_masses: [[&[PointMass<T>]; 4]; 2] = [
            [none, none, &[lua], &[lfa, lh]],
            [none, none, &[rua], &[rfa, rh]],
        ];
        let leg = |side: Side, k: usize, first: usize| {
            let s = side.index();
            let sg = side.sign::<f64>();
            // (position, axis, parent offset within the leg)
            let (at, ax) = match k {
                0 => (n.hip(side), axis(0.0, -1.0, 0.0)),
                1 => (n.hip(side), axis(-sg, 0.0, 0.0)),
                2 => (n.hip(side), axis(0.0, 0.0, -sg)),
                3 => (n.knee(side), axis(0.0, 1.0, 0.0)),
                4 => (n.ankle(side), axis(0.0, -1.0, 0.0)),
                _ => (n.ankle(side), axis(-sg, 0.0, 0.0)),
            };
            Entry {
                name: NAMES[s][k],
                parent: if k == 0 {
                    LinkId::Base
                } else {
                    LinkId::Joint(first + k - 1)
                },
                at,
                axis: ax,
                masses: masses[s][k],
            }
        };
        let arm = |side: Side, k: usize, first: usize| {
            let s = side.index();
            let sg = side.sign::<f64>();
            let (at, ax) = match k {
                0 => (n.shoulder(side), axis(0.0, -1.0, 0.0)),
                1 => (n.shoulder(side), axis(sg, 0.0, 0.0)),
                2 => (n.shoulder(side), axis(0.0, 0.0, -sg)),
                _ => (n.elbow(side), axis(0.0, -1.0, 0.0)),
            };
            Entry {
                name: ARM_NAMES[s][k],
                parent: if k == 0 {
                    LinkId::Joint(LUMBAR + 2)
                } else {
                    LinkId::Joint(first + k - 1)
                },
                at,
                axis: ax,
                masses: arm_masses[s][k],
            }
        };
        let lumbar = |k: usize| Entry {
            name: [
                "lumbar_flexion",
                "lumbar_lateral_bending",
                "lumbar_rotation",
            ][k],
            parent: if k == 0 {
                LinkId::Base
            } else {
                LinkId::Joint(LUMBAR + k - 1)
            },
            at: n.lumbar(),
            axis: [
                axis(0.0, 1.0, 0.0),
                axis(-1.0, 0.0, 0.0),
                axis(0.0, 0.0, 1.0),
            ][k],
            masses: if k == 2 { &trunk } else { none },
        };
        let (r, l) = (Side::Right, Side::Left);
        let (joints, links) = tree([
            leg(r, 0, RIGHT_LEG),
            leg(r, 1, RIGHT_LEG),
            leg(r, 2, RIGHT_LEG),
            leg(r, 3, RIGHT_LEG),
            leg(r, 4, RIGHT_LEG),
            leg(r, 5, RIGHT_LEG),
            leg(l, 0, LEFT_LEG),
            leg(l, 1, LEFT_LEG),
            leg(l, 2, LEFT_LEG),
            leg(l, 3, LEFT_LEG),
            leg(l, 4, LEFT_LEG),
            leg(l, 5, LEFT_LEG),
            lumbar(0),
            lumbar(1),
            lumbar(2),
            arm(r, 0, RIGHT_ARM),
            arm(r, 1, RIGHT_ARM),
            arm(r, 2, RIGHT_ARM),
            arm(r, 3, RIGHT_ARM),
            arm(l, 0, LEFT_ARM),
            arm(l, 1, LEFT_ARM),
            arm(l, 2, LEFT_ARM),
            arm(l, 3, LEFT_ARM),
        ]);
        let hand = |side: Side, elbow: usize| {
            Some(Hand {
                link: LinkId::Joint(elbow),
                grip: n.grip(side) - n.elbow(side),
            })
        };
        let foot = |side: Side, first: usize| {
            Some(n.foot_contact(
                side,
                LinkId::Joint(first + 5),
                n.ankle(side),
                a.foot_half_width,
            ))
        };
        BodyModel::new(ModelParts {
            base: lump(&[n.lower_trunk()], Vector3::zeros()),
            joints,
            links,
            hands: [hand(l, LEFT_ARM + 3), hand(r, RIGHT_ARM + 3)],
            feet: [foot(l, LEFT_LEG), foot(r, RIGHT_LEG)],
        })
    }
}

/// One arm on its own: Σ0 at the shoulder joint centre, parallel to the
/// trunk; shoulder flexion, abduction, internal rotation, elbow flexion
/// (the whole-body arm's axes and signs). The base link is massless.
pub mod arm {
    use super::*;

    /// Number of joints.
    pub const JOINTS: usize = 4;
    /// Shoulder flexion (axis −y).
    pub const FLEXION: usize = 0;
    /// Shoulder abduction (axis −x on the right, +x on the left).
    pub const ABDUCTION: usize = 1;
    /// Shoulder internal rotation (axis +z on the right, −z on the left).
    pub const ROTATION: usize = 2;
    /// Elbow flexion (axis −y).
    pub const ELBOW: usize = 3;

    /// Builds the arm on `side`.
    pub fn model<T: Real>(a: &Anthropometry<T>, side: Side) -> Result<BodyModel<T, JOINTS>, Error> {
        let n = Neutral::new(a, false)?;
        let at = n.shoulder(side);
        let rel = |p: PointMass<T>| (p.0, p.1 - at);
        let sg = side.sign::<f64>();
        let none: &[PointMass<T>] = &[];
        let upper = [rel(n.upper_arm(side))];
        let fore = [rel(n.forearm(side)), rel(n.hand(side))];
        let (joints, links) = tree([
            Entry {
                name: "shoulder_flexion",
                parent: LinkId::Base,
                at: Vector3::zeros(),
                axis: axis(0.0, -1.0, 0.0),
                masses: none,
            },
            Entry {
                name: "shoulder_abduction",
                parent: LinkId::Joint(FLEXION),
                at: Vector3::zeros(),
                axis: axis(sg, 0.0, 0.0),
                masses: none,
            },
            Entry {
                name: "shoulder_rotation",
                parent: LinkId::Joint(ABDUCTION),
                at: Vector3::zeros(),
                axis: axis(0.0, 0.0, -sg),
                masses: &upper,
            },
            Entry {
                name: "elbow",
                parent: LinkId::Joint(ROTATION),
                at: n.elbow(side) - at,
                axis: axis(0.0, -1.0, 0.0),
                masses: &fore,
            },
        ]);
        let mut hands = [None; 2];
        hands[side.index()] = Some(Hand {
            link: LinkId::Joint(ELBOW),
            grip: n.grip(side) - n.elbow(side),
        });
        BodyModel::new(ModelParts {
            base: Link {
                mass: T::zero(),
                com: Vector3::zeros(),
            },
            joints,
            links,
            hands,
            feet: [None; 2],
        })
    }
}
