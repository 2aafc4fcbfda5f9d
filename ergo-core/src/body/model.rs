//! Kinematic trees of revolute joints on a floating base.
//!
//! A [`BodyModel`] is the multibody model of section 2.2 of kim2021: a base
//! link (the pelvis, frame Σ0) whose pose `x0, θ0` is free in the world frame
//! Σ_W, and `N` revolute joints, each carrying one link with a mass and a
//! centre of mass. Joints are listed parents first, so one forward pass over
//! the array visits every link after its parent.
//!
//! Conventions:
//! - In the zero posture every link frame is parallel to Σ0; a joint is a
//!   translation `origin` (in its parent's frame) and a unit `axis` (the same
//!   vector in parent and child frames).
//! - Σ0 and Σ_W are right-handed with x forward, y to the left, z up.
//! - Named contact frames: a grip point per hand, heel and toe points per foot
//!   (on the sole), each on a link and with that link's orientation.

use nalgebra::Vector3;

use crate::Real;
use crate::body::Side;
use crate::error::{Error, Input, finite_all, non_negative};

/// A link of the tree, identified by the joint that moves it, or the base.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LinkId {
    /// The floating base (pelvis, frame Σ0).
    Base,
    /// The link moved by joint `i`.
    Joint(usize),
}

/// Mass properties of a rigid link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link<T> {
    /// Mass (kg).
    pub mass: T,
    /// Centre of mass in the link frame (m).
    pub com: Vector3<T>,
}

/// A revolute joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Joint<T> {
    /// Name, for tables and error reports.
    pub name: &'static str,
    /// The link this joint is attached to.
    pub parent: LinkId,
    /// Joint position in the parent link frame (m).
    pub origin: Vector3<T>,
    /// Rotation axis (unit; normalised by [`BodyModel::new`]). A positive
    /// angle turns the child about it by the right-hand rule.
    pub axis: Vector3<T>,
}

/// A hand: the grip point where tools are held and interaction forces act.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hand<T> {
    /// The link that carries the hand.
    pub link: LinkId,
    /// Grip point in the link frame; the hand frame has the link's orientation.
    pub grip: Vector3<T>,
}

/// A foot: heel and toe points on the sole, and the half-width of the sole
/// across the heel–toe line (for the support polygon).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Foot<T> {
    /// The link that carries the foot.
    pub link: LinkId,
    /// Heel point in the link frame.
    pub heel: Vector3<T>,
    /// Toe point in the link frame.
    pub toe: Vector3<T>,
    /// Half-width of the sole (m).
    pub half_width: T,
}

/// A validated kinematic tree with `N` revolute joints on a floating base.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyModel<T, const N: usize> {
    base: Link<T>,
    joints: [Joint<T>; N],
    links: [Link<T>; N],
    hands: [Option<Hand<T>>; 2],
    feet: [Option<Foot<T>>; 2],
    subtree_mass: [T; N],
    total_mass: T,
    axis_kind: [AxisKind; N],
    planar: bool,
    /// Parent joint of each joint, `N` for the base (for [`Chain`]).
    parents: [usize; N],
}

/// How a joint's axis enters the forward pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum AxisKind {
    /// `±e_index`: a rotation mixes two columns of the parent rotation
    /// (12 multiplications instead of a 3×3 product).
    Coordinate {
        /// Which coordinate axis.
        index: usize,
        /// Whether the axis is `−e_index`.
        negative: bool,
    },
    /// Any other unit vector: Rodrigues' formula and a 3×3 product.
    General,
}

impl AxisKind {
    fn of<T: Real>(axis: &Vector3<T>) -> Self {
        let on = |k: usize| (0..3).all(|b| b == k || axis[b] == T::zero());
        match (0..3).find(|&k| on(k)) {
            Some(index) => AxisKind::Coordinate {
                index,
                negative: axis[index] < T::zero(),
            },
            None => AxisKind::General,
        }
    }
}

/// Parts of a body model before validation; see [`BodyModel::new`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelParts<T, const N: usize> {
    /// The base link (pelvis).
    pub base: Link<T>,
    /// Joints, parents first.
    pub joints: [Joint<T>; N],
    /// `links[i]` is moved by `joints[i]`.
    pub links: [Link<T>; N],
    /// Hands by [`Side::index`].
    pub hands: [Option<Hand<T>>; 2],
    /// Feet by [`Side::index`].
    pub feet: [Option<Foot<T>>; 2],
}

impl<T: Real, const N: usize> BodyModel<T, N> {
    /// Validates the parts and builds the model.
    ///
    /// Errors name the first offending field: non-finite numbers, negative
    /// masses, a zero total mass, a zero axis, a parent that does not precede
    /// its joint, or a contact on a link that does not exist.
    pub fn new(mut parts: ModelParts<T, N>) -> Result<Self, Error> {
        non_negative(parts.base.mass, Input::BaseMass)?;
        finite_all(&parts.base.com, Input::BaseCom)?;
        for (i, (joint, link)) in parts.joints.iter_mut().zip(&parts.links).enumerate() {
            if let LinkId::Joint(p) = joint.parent
                && p >= i
            {
                return Err(Error::OutOfRange(Input::JointParent(i)));
            }
            finite_all(&joint.origin, Input::JointOrigin(i))?;
            finite_all(&joint.axis, Input::JointAxis(i))?;
            let norm = joint.axis.norm();
            if norm <= T::default_epsilon().sqrt() {
                return Err(Error::OutOfRange(Input::JointAxis(i)));
            }
            joint.axis /= norm;
            non_negative(link.mass, Input::LinkMass(i))?;
            finite_all(&link.com, Input::LinkCom(i))?;
        }
        for side in Side::BOTH {
            let what = Input::Contact(side);
            if let Some(hand) = &parts.hands[side.index()] {
                check_link::<N>(hand.link, what)?;
                finite_all(&hand.grip, what)?;
            }
            if let Some(foot) = &parts.feet[side.index()] {
                check_link::<N>(foot.link, what)?;
                finite_all(&foot.heel, what)?;
                finite_all(&foot.toe, what)?;
                non_negative(foot.half_width, what)?;
            }
        }
        let mut subtree_mass = parts.links.map(|l| l.mass);
        let mut total_mass = parts.base.mass;
        for i in (0..N).rev() {
            match parts.joints[i].parent {
                LinkId::Joint(p) => subtree_mass[p] += subtree_mass[i],
                LinkId::Base => total_mass += subtree_mass[i],
            }
        }
        if total_mass <= T::zero() {
            return Err(Error::NotPositive(Input::BodyMass));
        }
        let axis_kind = parts.joints.map(|j| AxisKind::of(&j.axis));
        let planar = axis_kind
            .iter()
            .all(|k| matches!(k, AxisKind::Coordinate { index: 1, .. }));
        let parents = parts.joints.map(|j| match j.parent {
            LinkId::Joint(p) => p,
            LinkId::Base => N,
        });
        Ok(Self {
            axis_kind,
            planar,
            parents,
            base: parts.base,
            joints: parts.joints,
            links: parts.links,
            hands: parts.hands,
            feet: parts.feet,
            subtree_mass,
            total_mass,
        })
    }

    /// The parts the model was built from (for editing and rebuilding).
    pub fn parts(&self) -> ModelParts<T, N> {
        ModelParts {
            base: self.base,
            joints: self.joints,
            links: self.links,
            hands: self.hands,
            feet: self.feet,
        }
    }

    /// The base link.
    pub fn base(&self) -> &Link<T> {
        &self.base
    }

    /// The joints, parents first.
    pub fn joints(&self) -> &[Joint<T>; N] {
        &self.joints
    }

    /// The links; `links()[i]` is moved by joint `i`.
    pub fn links(&self) -> &[Link<T>; N] {
        &self.links
    }

    /// The mass properties of a link, or `None` if the model has no such link.
    pub fn link(&self, id: LinkId) -> Option<&Link<T>> {
        match id {
            LinkId::Base => Some(&self.base),
            LinkId::Joint(i) => self.links.get(i),
        }
    }

    /// The hand on `side`.
    pub fn hand(&self, side: Side) -> Result<&Hand<T>, Error> {
        self.hands[side.index()]
            .as_ref()
            .ok_or(Error::MissingHand(side))
    }

    /// The foot on `side`.
    pub fn foot(&self, side: Side) -> Result<&Foot<T>, Error> {
        self.feet[side.index()]
            .as_ref()
            .ok_or(Error::MissingFoot(side))
    }

    /// Total mass `M` of the body (kg).
    pub fn total_mass(&self) -> T {
        self.total_mass
    }

    /// Mass of the subtree moved by joint `i` (link `i` and its descendants).
    pub fn subtree_mass(&self, i: usize) -> T {
        self.subtree_mass[i]
    }

    pub(crate) fn axis_kind(&self, i: usize) -> AxisKind {
        self.axis_kind[i]
    }

    /// Whether every joint turns about ±y: the model moves in the x–z plane
    /// of Σ0, and kinematics takes its planar fast path.
    pub fn is_planar(&self) -> bool {
        self.planar
    }

    /// The joints from `link` up to the base, nearest first (empty for the
    /// base and for a link the model does not have).
    pub fn chain(&self, link: LinkId) -> Chain<'_, N> {
        Chain {
            parents: &self.parents,
            next: match link {
                LinkId::Joint(i) if i < N => i,
                _ => N,
            },
        }
    }

    /// Index of the joint called `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }
}

fn check_link<const N: usize>(link: LinkId, what: Input) -> Result<(), Error> {
    match link {
        LinkId::Joint(i) if i >= N => Err(Error::OutOfRange(what)),
        _ => Ok(()),
    }
}

/// Iterator over the joints that move a link, from the link up to the base.
#[derive(Clone, Debug)]
pub struct Chain<'a, const N: usize> {
    /// Parent joint of each joint, `N` for the base.
    parents: &'a [usize; N],
    next: usize,
}

impl<const N: usize> Iterator for Chain<'_, N> {
    type Item = usize;

    fn next(&mut self) -> Option<usize> {
        let i = self.next;
        self.next = *self.parents.get(i)?;
        Some(i)
    }
}
