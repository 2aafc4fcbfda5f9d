//! Centre of pressure and the ground reaction that balances the body.
//!
//! kim2021 eq. 1 (kim2019 eq. 3): for a body on flat ground with negligible
//! change of spin angular momentum,
//!
//! `C_P,xy = C_M,xy − (C_Mz − C_Pz) / (C̈_Mz + g) · C̈_M,xy`.
//!
//! [`GroundReaction::balancing`] generalises it to hand loads: the ground
//! must supply the force `f = M (C̈_M + g ẑ) − Σ F_h` and the moment that
//! balances the weight, the inertial force and every hand wrench. On a flat
//! ground that is a force at one point of the ground plane, the CoP, plus a
//! free moment about the vertical; with no hand load the CoP is eq. 1, and
//! with a tool's weight it is eq. 1 applied to the tool-extended CoM of
//! eq. 4.
//!
//! ```
//! use ergo_core::observe::cop::cop;
//! use ergo_core::body::environment::Environment;
//! use nalgebra::{Vector2, Vector3};
//!
//! let env = Environment::<f64>::default();
//! // Static: the CoP is under the CoM.
//! let com = Vector3::new(0.05, 0.01, 0.98);
//! assert_eq!(cop(&com, &Vector3::zeros(), &env)?, Vector2::new(0.05, 0.01));
//! // Accelerating forward moves the CoP back.
//! let c = cop(&com, &Vector3::new(1.0, 0.0, 0.0), &env)?;
//! assert!((c.x - (0.05 - 0.98 / 9.81)).abs() < 1e-12);
//! # Ok::<(), ergo_core::Error>(())
//! ```

use nalgebra::{Vector2, Vector3};

use crate::Real;
use crate::body::Side;
use crate::body::environment::Environment;
use crate::body::kinematics::{Kinematics, Wrench};
use crate::error::{Error, Input, finite_all};
use crate::observe::load::HandLoads;
use crate::real;

/// kim2021 eq. 1: the CoP from the CoM position and acceleration (world x, y).
pub fn cop<T: Real>(
    com: &Vector3<T>,
    com_acc: &Vector3<T>,
    env: &Environment<T>,
) -> Result<Vector2<T>, Error> {
    finite_all(com, Input::Com)?;
    finite_all(com_acc, Input::ComAcceleration)?;
    let denom = com_acc.z + env.gravity();
    if !(denom > T::zero()) {
        return Err(Error::NoSupport);
    }
    let k = (com.z - env.ground_height()) / denom;
    Ok(Vector2::new(com.x - k * com_acc.x, com.y - k * com_acc.y))
}

/// Which feet carry the body.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stance {
    /// Single support on one foot.
    Single(Side),
    /// Double support on both feet.
    Double,
}

/// The share of the ground reaction carried by one foot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootReaction<T> {
    /// The foot.
    pub side: Side,
    /// Where the foot's reaction acts: its own CoP, on the ground plane (world).
    pub point: Vector3<T>,
    /// Force and free vertical moment the ground applies to the foot at `point`.
    pub wrench: Wrench<T>,
    /// The foot's share ζ of the total reaction (Σ ζ = 1).
    pub share: T,
}

/// The ground reaction that holds the body in (quasi-)static balance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundReaction<T> {
    /// Whole-body centre of pressure on the ground plane (world).
    pub cop: Vector3<T>,
    /// Total force of the ground on the body.
    pub force: Vector3<T>,
    /// Free moment about the vertical at the CoP.
    pub free_moment: T,
    /// Per foot, by [`Side::index`]; `None` for a foot not in contact.
    pub feet: [Option<FootReaction<T>>; 2],
}

impl<T: Real> GroundReaction<T> {
    /// The reaction balancing a body of the model's mass with its CoM at
    /// `com`, accelerating at `com_acc`, loaded by `loads` at the hands, and
    /// standing in `stance`.
    ///
    /// **Double-support rule.** With both feet down, statics alone do not fix
    /// the split. ergo uses the lever rule along the line between the foot
    /// centres `c_L`, `c_R` (heel–toe midpoints, projected on the ground):
    /// `ζ_R = clamp(t, 0, 1)` with `t` the position of the CoP's projection
    /// on that line (0 at `c_L`, 1 at `c_R`), `ζ_L = 1 − ζ_R`; foot `i`
    /// carries `ζ_i` of the force and free moment at `c_i + e`, where `e` is
    /// the CoP's offset from `ζ_L c_L + ζ_R c_R`. The feet's wrenches then sum
    /// exactly to the required one, and once the CoP is at or beyond a foot
    /// centre the whole reaction acts at the CoP on that foot: the
    /// single-support case.
    pub fn balancing<const N: usize>(
        kin: &Kinematics<'_, T, N>,
        com: &Vector3<T>,
        com_acc: &Vector3<T>,
        loads: &HandLoads<T>,
        stance: Stance,
        env: &Environment<T>,
    ) -> Result<Self, Error> {
        finite_all(com, Input::Com)?;
        finite_all(com_acc, Input::ComAcceleration)?;
        let model = kin.model();
        // Moments about x0, to keep the numbers small whatever the world origin.
        let r = kin.base_position();
        let body = (com_acc + Vector3::z() * env.gravity()) * model.total_mass();
        let mut total = Wrench {
            force: body,
            moment: (com - r).cross(&body),
        };
        for (side, w) in loads.iter() {
            let grip = kin.hand(side)?;
            total = total + (-*w).shifted(&grip, &r);
        }
        let f = total.force;
        if !(f.z > T::default_epsilon() * body.norm()) {
            return Err(Error::NoSupport);
        }
        let uz = env.ground_height() - r.z;
        let ux = (uz * f.x - total.moment.y) / f.z;
        let uy = (total.moment.x + uz * f.y) / f.z;
        let free_moment = total.moment.z - (ux * f.y - uy * f.x);
        let cop = r + Vector3::new(ux, uy, uz);
        let mut reaction = Self {
            cop,
            force: f,
            free_moment,
            feet: [None; 2],
        };
        let whole = Wrench {
            force: f,
            moment: Vector3::z() * free_moment,
        };
        match stance {
            Stance::Single(side) => {
                model.foot(side)?;
                reaction.feet[side.index()] = Some(FootReaction {
                    side,
                    point: cop,
                    wrench: whole,
                    share: T::one(),
                });
            }
            Stance::Double => {
                let centre = |side| -> Result<Vector3<T>, Error> {
                    let (heel, toe) = kin.heel_toe(side)?;
                    let mid = (heel + toe) * real::<T>(0.5);
                    Ok(Vector3::new(mid.x, mid.y, env.ground_height()))
                };
                let (cl, cr) = (centre(Side::Left)?, centre(Side::Right)?);
                let d = cr - cl;
                let dd = d.norm_squared();
                let t = if dd > T::default_epsilon() {
                    ((cop - cl).dot(&d) / dd).clamp(T::zero(), T::one())
                } else {
                    real(0.5)
                };
                let shares = [T::one() - t, t];
                let offset = cop - (cl * shares[0] + cr * shares[1]);
                for (side, c) in [(Side::Left, cl), (Side::Right, cr)] {
                    let share = shares[side.index()];
                    reaction.feet[side.index()] = Some(FootReaction {
                        side,
                        point: c + offset,
                        wrench: whole * share,
                        share,
                    });
                }
            }
        }
        Ok(reaction)
    }

    /// The feet in contact with their reactions.
    pub fn contacts(&self) -> impl Iterator<Item = &FootReaction<T>> {
        self.feet.iter().flatten()
    }
}
