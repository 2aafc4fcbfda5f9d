//! Segment masses, lengths and centres of mass from body mass, stature and sex.
//!
//! Sources (transcribed in `shared/reference/biomech.md` §2):
//! - **Masses and centres of mass**: de Leva P., "Adjustments to
//!   Zatsiorsky–Seluyanov's segment inertia parameters", *J Biomech*
//!   29(9):1223–1230, 1996, Table 4 (male and female columns).
//! - **Limb lengths and joint heights** as fractions of stature H: Drillis &
//!   Contini (1966), as given in Winter, *Biomechanics and Motor Control of
//!   Human Movement*, 4th ed., Fig. 4.1: upper arm 0.186 H, forearm 0.146 H,
//!   hand 0.108 H, thigh 0.245 H, shank 0.246 H, foot 0.152 H, ankle height
//!   0.039 H, shoulder height 0.818 H, shoulder width 0.259 H, hip width
//!   0.191 H.
//! - **Trunk and head lengths** (no Drillis–Contini value between the hip
//!   and the shoulder landmarks): de Leva's reference-subject lengths scaled
//!   by H / H_ref (H_ref = 1.741 m male, 1.735 m female).
//!
//! Choices of ergo, not table values (every one is a public field to override):
//! - hip joint centres lie ± ¼ of the hip width from the midline (midway
//!   between the midline and the lateral hip surface);
//! - shoulder joint centres lie ± 0.4 of the shoulder width from the midline
//!   (the Drillis–Contini width includes the deltoids lateral to the joint);
//! - the ankle joint lies above the point a quarter of the foot length in
//!   front of the heel, and the sole is 0.055 H wide (the foot width of
//!   Winter's Fig. 4.1, quoted from memory: check before relying on it);
//! - the foot's centre of mass lies at half the ankle height above the sole.
//!
//! ```
//! use ergo_core::body::anthropometry::{Anthropometry, Sex};
//!
//! let mut a = Anthropometry::<f64>::de_leva(Sex::Male, 75.0, 1.80)?;
//! assert!((a.total_mass() - 75.0).abs() < 1e-9);
//! assert!((a.thigh.mass - 0.1416 * 75.0).abs() < 1e-12); // de Leva: 14.16 %
//! assert!((a.upper_arm.length - 0.186 * 1.80).abs() < 1e-12); // Drillis–Contini
//! a.thigh.mass = 11.0; // every segment can be overridden before building a preset
//! a.validate()?;
//! # Ok::<(), ergo_core::Error>(())
//! ```

use crate::Real;
use crate::error::{Error, Input, finite, positive};
use crate::real;

/// Sex column of the anthropometric tables.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Sex {
    /// de Leva's male column.
    Male,
    /// de Leva's female column.
    Female,
}

/// A body segment between two landmarks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment<T> {
    /// Mass (kg).
    pub mass: T,
    /// Distance between the two landmarks (m).
    pub length: T,
    /// Centre of mass as a fraction of `length` from the origin landmark
    /// (de Leva's convention: the proximal end for limbs, the upper end for
    /// head and trunk).
    pub com: T,
}

impl<T: Real> Segment<T> {
    /// Checks mass > 0, length > 0 and 0 ≤ com ≤ 1, naming the segment.
    pub fn validate(&self, name: &'static str) -> Result<(), Error> {
        let what = Input::Segment(name);
        positive(self.mass, what)?;
        positive(self.length, what)?;
        finite(self.com, what)?;
        if self.com < T::zero() || self.com > T::one() {
            return Err(Error::OutOfRange(what));
        }
        Ok(())
    }
}

/// The anthropometry of one subject: every number the body presets use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Anthropometry<T> {
    /// Stature H (m): the head vertex height in the neutral standing pose.
    pub stature: T,
    /// Head, vertex to C7 (VERT–CERV).
    pub head: Segment<T>,
    /// Upper trunk (thorax), suprasternale to xiphoid (SUPR–XYPH).
    pub upper_trunk: Segment<T>,
    /// Middle trunk (abdomen), xiphoid to omphalion (XYPH–OMPH).
    pub middle_trunk: Segment<T>,
    /// Lower trunk (pelvis), omphalion to mid-hip (OMPH–MIDH).
    pub lower_trunk: Segment<T>,
    /// Upper arm, shoulder to elbow joint centre (SJC–EJC).
    pub upper_arm: Segment<T>,
    /// Forearm, elbow to wrist joint centre (EJC–WJC).
    pub forearm: Segment<T>,
    /// Hand, wrist joint centre to the tip of the third finger (WJC–DAC3).
    pub hand: Segment<T>,
    /// Thigh, hip to knee joint centre (HJC–KJC).
    pub thigh: Segment<T>,
    /// Shank, knee to ankle joint centre (KJC–AJC).
    pub shank: Segment<T>,
    /// Foot, heel to toe tip (HEEL–TTIP).
    pub foot: Segment<T>,
    /// Height of the ankle joint centre above the sole (m).
    pub ankle_height: T,
    /// Height of the shoulder joint centres above the sole (m).
    pub shoulder_height: T,
    /// Lateral distance of each hip joint centre from the midline (m).
    pub hip_half_spacing: T,
    /// Lateral distance of each shoulder joint centre from the midline (m).
    pub shoulder_half_spacing: T,
    /// Horizontal distance from the heel back to the ankle joint centre (m).
    pub heel_to_ankle: T,
    /// Half the width of the sole (m).
    pub foot_half_width: T,
}

/// One row of de Leva (1996) Table 4: mass (% of body mass), CoM (% of the
/// length from the origin landmark), reference-subject length (mm).
#[derive(Clone, Copy)]
struct Row {
    mass: f64,
    com: f64,
    length_mm: f64,
}

const fn row(mass: f64, com: f64, length_mm: f64) -> Row {
    Row {
        mass,
        com,
        length_mm,
    }
}

/// de Leva (1996) Table 4, in the order head, upper, middle, lower trunk,
/// upper arm, forearm, hand (to DAC3), thigh, shank (to AJC), foot.
const MALE: [Row; 10] = [
    row(6.94, 50.02, 242.9),
    row(15.96, 29.99, 170.7),
    row(16.33, 45.02, 215.5),
    row(11.17, 61.15, 145.7),
    row(2.71, 57.72, 281.7),
    row(1.62, 45.74, 268.9),
    row(0.61, 36.24, 187.9),
    row(14.16, 40.95, 422.2),
    row(4.33, 43.95, 440.3),
    row(1.37, 44.15, 258.1),
];
const FEMALE: [Row; 10] = [
    row(6.68, 48.41, 243.7),
    row(15.45, 20.77, 142.5),
    row(14.65, 45.12, 205.3),
    row(12.47, 49.20, 181.5),
    row(2.55, 57.54, 275.1),
    row(1.38, 45.59, 264.3),
    row(0.56, 34.27, 170.1),
    row(14.78, 36.12, 368.5),
    row(4.81, 43.52, 438.6),
    row(1.29, 40.14, 228.3),
];
/// de Leva's reference statures (m): male, female.
const REFERENCE_STATURE: [f64; 2] = [1.741, 1.735];

/// Drillis–Contini segment lengths as fractions of stature (Winter Fig. 4.1).
mod drillis_contini {
    pub(super) const UPPER_ARM: f64 = 0.186;
    pub(super) const FOREARM: f64 = 0.146;
    pub(super) const HAND: f64 = 0.108;
    pub(super) const THIGH: f64 = 0.245;
    pub(super) const SHANK: f64 = 0.246;
    pub(super) const FOOT: f64 = 0.152;
    pub(super) const ANKLE_HEIGHT: f64 = 0.039;
    pub(super) const SHOULDER_HEIGHT: f64 = 0.818;
    pub(super) const SHOULDER_WIDTH: f64 = 0.259;
    pub(super) const HIP_WIDTH: f64 = 0.191;
    /// Foot width, quoted from memory of Winter Fig. 4.1.
    pub(super) const FOOT_WIDTH: f64 = 0.055;
}

impl<T: Real> Anthropometry<T> {
    /// The anthropometry of a subject of `body_mass` (kg) and `stature` (m)
    /// from de Leva's table for `sex` and the Drillis–Contini proportions.
    ///
    /// The segment masses sum to the body mass up to the table's rounding
    /// (100.00 % male, 99.99 % female).
    pub fn de_leva(sex: Sex, body_mass: T, stature: T) -> Result<Self, Error> {
        positive(body_mass, Input::BodyMass)?;
        positive(stature, Input::Stature)?;
        let (table, h_ref) = match sex {
            Sex::Male => (&MALE, REFERENCE_STATURE[0]),
            Sex::Female => (&FEMALE, REFERENCE_STATURE[1]),
        };
        let h = stature;
        let frac = |x: f64| real::<T>(x) * h;
        let segment = |r: Row, length: T| Segment {
            mass: body_mass * real::<T>(r.mass / 100.0),
            length,
            com: real::<T>(r.com / 100.0),
        };
        let scaled = |r: Row| segment(r, real::<T>(r.length_mm / 1000.0 / h_ref) * h);
        use drillis_contini as dc;
        Ok(Self {
            stature,
            head: scaled(table[0]),
            upper_trunk: scaled(table[1]),
            middle_trunk: scaled(table[2]),
            lower_trunk: scaled(table[3]),
            upper_arm: segment(table[4], frac(dc::UPPER_ARM)),
            forearm: segment(table[5], frac(dc::FOREARM)),
            hand: segment(table[6], frac(dc::HAND)),
            thigh: segment(table[7], frac(dc::THIGH)),
            shank: segment(table[8], frac(dc::SHANK)),
            foot: segment(table[9], frac(dc::FOOT)),
            ankle_height: frac(dc::ANKLE_HEIGHT),
            shoulder_height: frac(dc::SHOULDER_HEIGHT),
            hip_half_spacing: frac(dc::HIP_WIDTH / 4.0),
            shoulder_half_spacing: frac(dc::SHOULDER_WIDTH * 0.4),
            heel_to_ankle: frac(dc::FOOT / 4.0),
            foot_half_width: frac(dc::FOOT_WIDTH / 2.0),
        })
    }

    /// Checks every segment and geometric parameter, naming the first bad one.
    pub fn validate(&self) -> Result<(), Error> {
        positive(self.stature, Input::Stature)?;
        let segments = [
            (&self.head, "head"),
            (&self.upper_trunk, "upper trunk"),
            (&self.middle_trunk, "middle trunk"),
            (&self.lower_trunk, "lower trunk"),
            (&self.upper_arm, "upper arm"),
            (&self.forearm, "forearm"),
            (&self.hand, "hand"),
            (&self.thigh, "thigh"),
            (&self.shank, "shank"),
            (&self.foot, "foot"),
        ];
        for (segment, name) in segments {
            segment.validate(name)?;
        }
        let geometry = [
            (self.ankle_height, "ankle height"),
            (self.shoulder_height, "shoulder height"),
            (self.hip_half_spacing, "hip half spacing"),
            (self.shoulder_half_spacing, "shoulder half spacing"),
            (self.heel_to_ankle, "heel to ankle"),
            (self.foot_half_width, "foot half width"),
        ];
        for (value, name) in geometry {
            positive(value, Input::Geometry(name))?;
        }
        Ok(())
    }

    /// Total mass of the segments: the body mass up to the table's rounding.
    pub fn total_mass(&self) -> T {
        self.head.mass
            + self.upper_trunk.mass
            + self.middle_trunk.mass
            + self.lower_trunk.mass
            + (self.upper_arm.mass
                + self.forearm.mass
                + self.hand.mass
                + self.thigh.mass
                + self.shank.mass
                + self.foot.mass)
                * real::<T>(2.0)
    }

    /// Height of the hip joint centres above the sole: ankle height + shank + thigh.
    pub fn hip_height(&self) -> T {
        self.ankle_height + self.shank.length + self.thigh.length
    }
}
