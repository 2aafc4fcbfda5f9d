//! From the stream to ergo-core's body state: base pose `x0, θ0` and joint
//! angles `q_h` of the `sagittal` (5 joints) and `whole_body` (23 joints)
//! presets, from segment poses (type 02) or joint angles (type 20), plus the
//! type-24 centre of mass in ergo's world frame.
//!
//! # Frames
//!
//! MVN's global frame (fact sheet §7) is Z-up and right-handed, in metres,
//! with x along the heading chosen at calibration; ergo's world frame
//! (`ergo_core` crate docs) is also right-handed with x forward, y left and
//! z up, in metres, with gravity along −z. The axes therefore coincide, and
//! an [`Alignment`] (a rotation and a translation, identity by default)
//! places MVN's origin and heading in ergo's world: it is applied to the
//! pelvis pose and to the CoM; relative rotations, and so the joint angles,
//! do not depend on it.
//!
//! MVN segment frames are aligned with the global frame in the calibration
//! (neutral) pose, x forward, y left, z up, with the origin at the proximal
//! joint and the pelvis origin midway between the hip joints. This is MVN's
//! published segment convention; the fact sheet does not cover it, and it is
//! what lets the pelvis pose be ergo's Σ0 (de Leva's MIDH, axes x forward,
//! y left, z up in the zero posture) and the zero posture be the neutral pose.
//!
//! # Joint angles from segment poses
//!
//! Each group of consecutive ergo joints between two links corresponds to an
//! MVN parent and child segment ([`JointGroup`]). The relative rotation
//! `R = R_parentᵀ R_child` is decomposed into rotations about the joints'
//! own axes, in the model's order (`R = R(a₁, q₁) R(a₂, q₂) R(a₃, q₃)`, the
//! axes read from the model: each must be ±x, ±y or ±z). ergo's 3-DoF chains
//! (hip, lumbar, shoulder) turn about the lateral axis first, then the
//! anterior axis, then the vertical one: the ISB ZXY sequence MVN uses
//! (§4.6). Groups of fewer than three joints take the leading angles of the
//! decomposition completed with the missing axes in the order x, z, y, so a
//! 1-DoF flexion joint gets the flexion of a lateral–anterior–vertical
//! sequence, and the 2-DoF ankle its dorsiflexion and inversion. This is
//! exact when the real joint turns only about the model's axes, and the
//! natural projection otherwise (for example, the sagittal model's shoulder
//! joins the pelvis to the upper arm, so trunk bending is added to it).
//!
//! # Joint angles from type 20
//!
//! Type 20 gives, per joint, the ZXY angles `(x, y, z)` in degrees (x
//! abduction/adduction or lateral bending, y axial rotation, z flexion).
//! The ergo joints of a group take `(z, x, y)` in that order, converted to
//! radians, with ergo's anatomical signs (flexion, adduction, internal
//! rotation, dorsiflexion, inversion, knee flexion positive; shoulder
//! abduction positive; lumbar bending and rotation positive to the left).
//! That the stream uses the same signs on both sides (the ISB mirroring)
//! is an assumption: the fact sheet gives the sequence and the axes, not the
//! signs (§4.6, labelled "impl"); the segment-pose path does not depend on it and is
//! the one to trust when they disagree. Joints are found by their position
//! in the datagram (§6) and their IDs are checked against the table.

use core::fmt;

use ergo_core::body::Side;
use ergo_core::body::kinematics::Posture;
use ergo_core::body::model::BodyModel;
use ergo_core::body::presets::{sagittal, whole_body};
use ergo_core::{Real, real};
use nalgebra::{Matrix3, Quaternion, SVector, UnitQuaternion, Vector2, Vector3};

use crate::com::CenterOfMass;
use crate::header::Header;
use crate::items::{Items, JointAngle, QuatPose};
use crate::segments::{BODY_SEGMENTS, JOINT_TABLE, Segment, joint};

/// Why a sample could not be mapped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum MapError {
    /// A body segment the mapping needs is not in the sample.
    MissingSegment(Segment),
    /// A segment's quaternion is not of unit norm (within 1e-3).
    NotUnit(Segment),
    /// The type-20 datagram has no joint at this wire index.
    MissingJoint(usize),
    /// The joint at this wire index has other IDs than the table of §6.
    UnexpectedJoint(usize),
    /// A joint of the model has an axis other than ±x, ±y or ±z.
    AxisNotCoordinate(usize),
    /// A joint group repeats an axis, or the groups do not cover every joint once.
    BadGroups,
    /// ergo-core refused the result.
    Core(ergo_core::Error),
    /// A whole pose sample's item count is not the header's body + props +
    /// fingers (e.g. 65 items with no props and no fingers).
    SegmentCounts {
        /// Items in the sample.
        items: u8,
        /// Body segments in the header.
        body: u8,
        /// Props in the header.
        props: u8,
        /// Finger segments in the header.
        fingers: u8,
    },
    /// A pose item's segment ID is out of order: the body segments must be
    /// 1, 2, … and every later ID above the one before.
    SegmentId {
        /// Item index in the sample.
        index: usize,
        /// Its segment ID.
        id: i32,
    },
}

impl fmt::Display for MapError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MapError::MissingSegment(s) => write!(f, "segment {s:?} missing from the sample"),
            MapError::NotUnit(s) => write!(f, "quaternion of segment {s:?} is not unit"),
            MapError::MissingJoint(i) => {
                write!(f, "joint {i} missing from the joint-angle datagram")
            }
            MapError::UnexpectedJoint(i) => write!(f, "joint {i} has unexpected point IDs"),
            MapError::AxisNotCoordinate(i) => {
                write!(f, "axis of joint {i} is not a coordinate axis")
            }
            MapError::BadGroups => f.write_str("joint groups do not cover the model"),
            MapError::SegmentCounts {
                items,
                body,
                props,
                fingers,
            } => write!(
                f,
                "{items} pose items, but the header counts {body} body segments, {props} props and {fingers} finger segments"
            ),
            MapError::SegmentId { index, id } => {
                write!(f, "pose item {index} has segment ID {id}, out of order")
            }
            MapError::Core(e) => write!(f, "ergo-core: {e}"),
        }
    }
}

impl core::error::Error for MapError {}

impl From<ergo_core::Error> for MapError {
    fn from(e: ergo_core::Error) -> Self {
        MapError::Core(e)
    }
}

/// Where MVN's global frame sits in ergo's world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Alignment<T: Real> {
    /// Rotation from MVN axes to ergo world axes.
    pub rotation: UnitQuaternion<T>,
    /// MVN's origin in ergo's world frame (m).
    pub translation: Vector3<T>,
}

impl<T: Real> Default for Alignment<T> {
    fn default() -> Self {
        Self {
            rotation: UnitQuaternion::identity(),
            translation: Vector3::zeros(),
        }
    }
}

impl<T: Real> Alignment<T> {
    /// A point from MVN's frame into ergo's world.
    pub fn point(&self, p: &Vector3<T>) -> Vector3<T> {
        self.rotation * p + self.translation
    }

    /// A free vector (velocity, acceleration) from MVN's axes into ergo's.
    pub fn vector(&self, v: &Vector3<T>) -> Vector3<T> {
        self.rotation * v
    }
}

fn vec3<T: Real>(v: &[f32; 3]) -> Vector3<T> {
    Vector3::new(
        real(f64::from(v[0])),
        real(f64::from(v[1])),
        real(f64::from(v[2])),
    )
}

/// Checks the segment IDs of a whole type-02 sample against its header
/// (§2.5.1, §5): when the header gives its counts (MVN 2019 on), body +
/// props + fingers must be the item count ([`MapError::SegmentCounts`]); the
/// first `body` items must be segments 1, 2, … in order and every later ID
/// above the one before ([`MapError::SegmentId`]). IDs from 0 would map
/// every segment onto its neighbour, a repeated ID would overwrite one.
pub fn check_segments(header: &Header, items: Items<'_, QuatPose>) -> Result<(), MapError> {
    let (body, props, fingers) = (header.body_segments, header.props, header.fingers);
    let declared = u16::from(body) + u16::from(props) + u16::from(fingers);
    if declared != 0 && declared != u16::from(header.item_count) {
        return Err(MapError::SegmentCounts {
            items: header.item_count,
            body,
            props,
            fingers,
        });
    }
    let mut last = 0;
    for (index, item) in items.enumerate() {
        let id = item.segment;
        let in_order = if index < usize::from(body) {
            usize::try_from(id).is_ok_and(|id| id == index + 1)
        } else {
            id > last
        };
        if !in_order {
            return Err(MapError::SegmentId { index, id });
        }
        last = id;
    }
    Ok(())
}

/// The body-segment poses of one type-02 sample, in MVN's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentPoses<T: Real> {
    position: [Vector3<T>; BODY_SEGMENTS],
    orientation: [UnitQuaternion<T>; BODY_SEGMENTS],
    present: u32,
}

impl<T: Real> SegmentPoses<T> {
    /// Collects the body segments of a type-02 item list (props and fingers
    /// are skipped). Quaternions must be of unit norm within 1e-3 and are
    /// renormalised; their sign is free (§4.2).
    pub fn from_items(items: impl IntoIterator<Item = QuatPose>) -> Result<Self, MapError> {
        let mut s = Self {
            position: [Vector3::zeros(); BODY_SEGMENTS],
            orientation: [UnitQuaternion::identity(); BODY_SEGMENTS],
            present: 0,
        };
        for item in items {
            let Some(seg) = Segment::from_id(item.segment) else {
                continue;
            };
            let [w, x, y, z] = item.orientation.map(|c| real::<T>(f64::from(c)));
            let q = Quaternion::new(w, x, y, z);
            if (q.norm_squared() - T::one()).abs() > real(1e-3) {
                return Err(MapError::NotUnit(seg));
            }
            let i = seg.index();
            if let (Some(p), Some(o)) = (s.position.get_mut(i), s.orientation.get_mut(i)) {
                *p = vec3(&item.position);
                *o = UnitQuaternion::new_normalize(q);
                s.present |= 1 << i;
            }
        }
        Ok(s)
    }

    /// The pose of `segment`, if the sample had it.
    pub fn get(&self, segment: Segment) -> Result<(&Vector3<T>, &UnitQuaternion<T>), MapError> {
        let i = segment.index();
        let missing = MapError::MissingSegment(segment);
        if self.present & (1 << i) == 0 {
            return Err(missing);
        }
        Ok((
            self.position.get(i).ok_or(missing)?,
            self.orientation.get(i).ok_or(missing)?,
        ))
    }
}

/// Consecutive ergo joints that together join two MVN segments.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct JointGroup {
    /// First ergo joint index.
    pub first: usize,
    /// Number of joints, 1–3.
    pub count: usize,
    /// MVN segment on the ergo parent link.
    pub parent: Segment,
    /// MVN segment on the ergo child link.
    pub child: Segment,
    /// Wire index of the type-20 joint with the same angles.
    pub joint: usize,
    /// A type-20 joint whose angles are added (the sagittal shoulder joins
    /// the pelvis, type 20 gives pelvis–T8 and T8–upper arm).
    pub via: Option<usize>,
}

const fn group(
    first: usize,
    count: usize,
    parent: Segment,
    child: Segment,
    joint: usize,
) -> JointGroup {
    JointGroup {
        first,
        count,
        parent,
        child,
        joint,
        via: None,
    }
}

/// One side's limb segments and type-20 joints.
struct Limbs {
    upper_leg: Segment,
    lower_leg: Segment,
    foot: Segment,
    upper_arm: Segment,
    forearm: Segment,
    hip: usize,
    knee: usize,
    ankle: usize,
    shoulder: usize,
    elbow: usize,
}

const fn limbs(side: Side) -> Limbs {
    use Segment::*;
    match side {
        Side::Right => Limbs {
            upper_leg: RightUpperLeg,
            lower_leg: RightLowerLeg,
            foot: RightFoot,
            upper_arm: RightUpperArm,
            forearm: RightForearm,
            hip: joint::RIGHT_HIP,
            knee: joint::RIGHT_KNEE,
            ankle: joint::RIGHT_ANKLE,
            shoulder: joint::T8_RIGHT_UPPER_ARM,
            elbow: joint::RIGHT_ELBOW,
        },
        Side::Left => Limbs {
            upper_leg: LeftUpperLeg,
            lower_leg: LeftLowerLeg,
            foot: LeftFoot,
            upper_arm: LeftUpperArm,
            forearm: LeftForearm,
            hip: joint::LEFT_HIP,
            knee: joint::LEFT_KNEE,
            ankle: joint::LEFT_ANKLE,
            shoulder: joint::T8_LEFT_UPPER_ARM,
            elbow: joint::LEFT_ELBOW,
        },
    }
}

const fn sagittal_groups(side: Side) -> [JointGroup; sagittal::JOINTS] {
    let l = limbs(side);
    let shoulder = JointGroup {
        via: Some(joint::PELVIS_T8),
        ..group(
            sagittal::SHOULDER,
            1,
            Segment::Pelvis,
            l.upper_arm,
            l.shoulder,
        )
    };
    [
        group(sagittal::HIP, 1, Segment::Pelvis, l.upper_leg, l.hip),
        group(sagittal::KNEE, 1, l.upper_leg, l.lower_leg, l.knee),
        group(sagittal::ANKLE, 1, l.lower_leg, l.foot, l.ankle),
        shoulder,
        group(sagittal::ELBOW, 1, l.upper_arm, l.forearm, l.elbow),
    ]
}

/// The sagittal model's groups with the hand and foot on the right.
pub const SAGITTAL_RIGHT: [JointGroup; sagittal::JOINTS] = sagittal_groups(Side::Right);
/// The sagittal model's groups with the hand and foot on the left.
pub const SAGITTAL_LEFT: [JointGroup; sagittal::JOINTS] = sagittal_groups(Side::Left);

const fn whole_body_groups() -> [JointGroup; 11] {
    let (r, l) = (limbs(Side::Right), limbs(Side::Left));
    let (rl, ll) = (whole_body::RIGHT_LEG, whole_body::LEFT_LEG);
    let (ra, la) = (whole_body::RIGHT_ARM, whole_body::LEFT_ARM);
    [
        group(rl, 3, Segment::Pelvis, r.upper_leg, r.hip),
        group(rl + 3, 1, r.upper_leg, r.lower_leg, r.knee),
        group(rl + 4, 2, r.lower_leg, r.foot, r.ankle),
        group(ll, 3, Segment::Pelvis, l.upper_leg, l.hip),
        group(ll + 3, 1, l.upper_leg, l.lower_leg, l.knee),
        group(ll + 4, 2, l.lower_leg, l.foot, l.ankle),
        group(
            whole_body::LUMBAR,
            3,
            Segment::Pelvis,
            Segment::T8,
            joint::PELVIS_T8,
        ),
        group(ra, 3, Segment::T8, r.upper_arm, r.shoulder),
        group(ra + 3, 1, r.upper_arm, r.forearm, r.elbow),
        group(la, 3, Segment::T8, l.upper_arm, l.shoulder),
        group(la + 3, 1, l.upper_arm, l.forearm, l.elbow),
    ]
}

/// The whole-body model's groups.
pub const WHOLE_BODY: [JointGroup; 11] = whole_body_groups();

/// A joint axis: coordinate index and sign.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Axis<T> {
    index: usize,
    sign: T,
}

/// The mapping onto a body model with `N` joints.
#[derive(Clone, Copy, Debug)]
pub struct Mapping<T: Real, const N: usize> {
    groups: &'static [JointGroup],
    axes: [Axis<T>; N],
    /// Where MVN's frame sits in ergo's world.
    pub alignment: Alignment<T>,
}

impl<T: Real> Mapping<T, { sagittal::JOINTS }> {
    /// The mapping onto `presets::sagittal::model(_, side)`.
    pub fn sagittal(
        model: &BodyModel<T, { sagittal::JOINTS }>,
        side: Side,
    ) -> Result<Self, MapError> {
        let groups: &'static [JointGroup] = match side {
            Side::Right => &SAGITTAL_RIGHT,
            Side::Left => &SAGITTAL_LEFT,
        };
        Self::new(model, groups)
    }
}

impl<T: Real> Mapping<T, { whole_body::JOINTS }> {
    /// The mapping onto `presets::whole_body::model`.
    pub fn whole_body(model: &BodyModel<T, { whole_body::JOINTS }>) -> Result<Self, MapError> {
        Self::new(model, &WHOLE_BODY)
    }
}

impl<T: Real, const N: usize> Mapping<T, N> {
    /// A mapping from explicit groups; the axes are read from `model`.
    ///
    /// Every joint must be in exactly one group, every group must have 1–3
    /// joints with distinct coordinate axes.
    pub fn new(model: &BodyModel<T, N>, groups: &'static [JointGroup]) -> Result<Self, MapError> {
        let mut axes = [Axis {
            index: 0,
            sign: T::one(),
        }; N];
        for (i, j) in model.joints().iter().enumerate() {
            let index = (0..3)
                .find(|&k| (0..3).all(|b| b == k || j.axis[b] == T::zero()))
                .ok_or(MapError::AxisNotCoordinate(i))?;
            axes[i] = Axis {
                index,
                sign: j.axis[index].signum(),
            };
        }
        let mut covered = [false; N];
        for g in groups {
            let end = g.first.checked_add(g.count).ok_or(MapError::BadGroups)?;
            let joints = covered.get_mut(g.first..end).ok_or(MapError::BadGroups)?;
            if !(1..=3).contains(&g.count) || joints.iter().any(|&c| c) {
                return Err(MapError::BadGroups);
            }
            joints.fill(true);
            let ix = axes.get(g.first..end).unwrap_or(&[]);
            if ix
                .iter()
                .enumerate()
                .any(|(a, x)| ix.iter().take(a).any(|y| y.index == x.index))
            {
                return Err(MapError::BadGroups);
            }
        }
        if covered.iter().any(|&c| !c) {
            return Err(MapError::BadGroups);
        }
        Ok(Self {
            groups,
            axes,
            alignment: Alignment::default(),
        })
    }

    /// The joint groups.
    pub fn groups(&self) -> &'static [JointGroup] {
        self.groups
    }

    /// The posture from segment poses: `x0, θ0` from the pelvis (through the
    /// [`Alignment`]), `q_h` from relative segment rotations.
    pub fn posture(&self, poses: &SegmentPoses<T>) -> Result<Posture<T, N>, MapError> {
        let (p, r) = poses.get(Segment::Pelvis)?;
        let mut q = SVector::<T, N>::zeros();
        for g in self.groups {
            let parent = poses.get(g.parent)?.1.to_rotation_matrix();
            let child = poses.get(g.child)?.1.to_rotation_matrix();
            let rel = parent.matrix().transpose() * child.matrix();
            // `new` checked the ranges; `get` keeps this path free of panics.
            let axes = self.axes.get(g.first..g.first + g.count).unwrap_or(&[]);
            let angles = decompose(&rel, complete(axes.iter().map(|a| a.index)));
            let out = q.as_mut_slice().get_mut(g.first..).unwrap_or(&mut []);
            for ((a, angle), slot) in axes.iter().zip(angles).zip(out) {
                *slot = angle * a.sign;
            }
        }
        Ok(Posture {
            position: self.alignment.point(p),
            orientation: self.alignment.rotation * r,
            q,
        })
    }

    /// The joint angles from a type-20 item list (wire order of §6).
    pub fn joint_angles(
        &self,
        joints: impl IntoIterator<Item = JointAngle>,
    ) -> Result<SVector<T, N>, MapError> {
        let mut table = [None; JOINT_TABLE.len()];
        for (slot, j) in table.iter_mut().zip(joints) {
            *slot = Some(j);
        }
        let angles = |index: usize| -> Result<[T; 3], MapError> {
            let j = table
                .get(index)
                .copied()
                .flatten()
                .ok_or(MapError::MissingJoint(index))?;
            let (_, parent, child) = JOINT_TABLE
                .get(index)
                .ok_or(MapError::MissingJoint(index))?;
            if (j.parent, j.child) != (*parent, *child) {
                return Err(MapError::UnexpectedJoint(index));
            }
            let [x, y, z] = j.angles_deg.map(|d| real::<T>(f64::from(d).to_radians()));
            Ok([z, x, y])
        };
        let mut q = SVector::<T, N>::zeros();
        for g in self.groups {
            let mut a = angles(g.joint)?;
            if let Some(via) = g.via {
                let b = angles(via)?;
                a = core::array::from_fn(|k| a[k] + b[k]);
            }
            let out = q.as_mut_slice().get_mut(g.first..).unwrap_or(&mut []);
            for (slot, angle) in out.iter_mut().zip(a).take(g.count) {
                *slot = angle;
            }
        }
        Ok(q)
    }

    /// The type-24 centre of mass in ergo's world.
    pub fn com(&self, com: &CenterOfMass) -> ComState<T> {
        let a = &self.alignment;
        ComState {
            position: a.point(&vec3(&com.position)),
            velocity: com.motion.map(|m| a.vector(&vec3(&m.velocity))),
            acceleration: com.motion.map(|m| a.vector(&vec3(&m.acceleration))),
        }
    }
}

/// The centre of mass as MVN estimated it, in ergo's world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComState<T: Real> {
    /// Position (m).
    pub position: Vector3<T>,
    /// Velocity (m/s), absent in the 12-byte form.
    pub velocity: Option<Vector3<T>>,
    /// Acceleration (m/s²), absent in the 12-byte form.
    pub acceleration: Option<Vector3<T>>,
}

impl<T: Real> ComState<T> {
    /// The centre of pressure of kim2021 eq. 1 from MVN's CoM position and
    /// acceleration, or `None` without an acceleration (12-byte form).
    pub fn cop(
        &self,
        env: &ergo_core::body::environment::Environment<T>,
    ) -> Option<Result<Vector2<T>, ergo_core::Error>> {
        self.acceleration
            .map(|acc| ergo_core::observe::cop::cop(&self.position, &acc, env))
    }
}

/// Three distinct axes: the given ones first, then the missing ones in the
/// order x, z, y.
fn complete(given: impl Iterator<Item = usize>) -> [usize; 3] {
    let mut out = [usize::MAX; 3];
    let mut n = 0;
    for a in given.chain([0, 2, 1]) {
        if n < 3 && !out.contains(&a) {
            out[n] = a;
            n += 1;
        }
    }
    out
}

/// Angles `[a, b, c]` with `R = R_i(a) R_j(b) R_k(c)` for distinct axes
/// `[i, j, k]`; `b` is in `[−π/2, π/2]`.
pub fn decompose<T: Real>(r: &Matrix3<T>, [i, j, k]: [usize; 3]) -> [T; 3] {
    // +1 for the cyclic orders (x y z, y z x, z x y), −1 for the others.
    let e = if (j + 3 - i) % 3 == 1 {
        T::one()
    } else {
        -T::one()
    };
    let m = |a: usize, b: usize| r.get((a, b)).copied().unwrap_or_else(T::zero);
    let b = (e * m(i, k)).atan2((m(i, i) * m(i, i) + m(i, j) * m(i, j)).sqrt());
    let a = (-e * m(j, k)).atan2(m(k, k));
    let c = (-e * m(i, j)).atan2(m(i, i));
    [a, b, c]
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Unit;

    #[test]
    fn decompose_inverts_every_axis_order() {
        let orders = [
            [0, 1, 2],
            [0, 2, 1],
            [1, 0, 2],
            [1, 2, 0],
            [2, 0, 1],
            [2, 1, 0],
        ];
        for order in orders {
            for (a, b, c) in [(0.3, -0.7, 1.1), (-2.5, 1.2, -0.4), (1.0, 0.0, 3.0)] {
                let rot = |ax: usize, t: f64| {
                    let u = Unit::new_normalize(Vector3::ith(ax, 1.0));
                    *nalgebra::Rotation3::from_axis_angle(&u, t).matrix()
                };
                let r = rot(order[0], a) * rot(order[1], b) * rot(order[2], c);
                let got = decompose(&r, order);
                for (g, w) in got.iter().zip([a, b, c]) {
                    assert!(
                        (g - w).abs() < 1e-12,
                        "{order:?}: {got:?} vs {:?}",
                        (a, b, c)
                    );
                }
            }
        }
    }

    #[test]
    fn completion_order() {
        assert_eq!(complete([1].into_iter()), [1, 0, 2]);
        assert_eq!(complete([1, 0].into_iter()), [1, 0, 2]);
        assert_eq!(complete([2].into_iter()), [2, 0, 1]);
        assert_eq!(complete([1, 0, 2].into_iter()), [1, 0, 2]);
    }
}
