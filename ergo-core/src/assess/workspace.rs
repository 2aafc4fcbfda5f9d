//! The workspace scan of muscular manipulability (kim2021 §3.1, §4).
//!
//! kim2021 normalises the capacity ratio `M(q)` by its maximum over the
//! arm's feasible workspace, found by scanning it once per subject (87 s in
//! the paper), and constrains `M̃ = M / M_max ≥ 80 %` (eq. 19). [`scan`]
//! evaluates `M` on a regular grid over a box of the four arm joints, then
//! refines the best grid point by a compass search (steps halved from half a
//! grid spacing, six times; at most 8 evaluations per move and 16 moves per
//! step size), so the cost is bounded and the result deterministic. Grid
//! points where the arm is singular count as `M = 0`. The grid values can be
//! written into caller-provided storage and read back by [`CapacityMap`], a
//! multilinear lookup of `M̃` for an optimiser.

use nalgebra::SVector;

use crate::Real;
use crate::assess::muscle::{ARM_JOINTS, ArmMuscles, muscular_manipulability};
use crate::body::Side;
use crate::body::kinematics::{Kinematics, Posture};
use crate::error::{Error, Input, finite_all};
use crate::real;

/// A box of arm joint angles (rad): flexion, abduction, rotation, elbow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmRange<T> {
    /// Lower bounds.
    pub lower: SVector<T, ARM_JOINTS>,
    /// Upper bounds.
    pub upper: SVector<T, ARM_JOINTS>,
}

impl<T: Real> ArmRange<T> {
    /// The range the moment-arm data cover ([`crate::assess::muscle`]): flexion and
    /// abduction 0–90°, rotation ±45°, elbow 0–120°.
    pub fn sampled() -> Self {
        let deg = |d: [f64; 4]| SVector::from(d.map(|x| real::<T>(x.to_radians())));
        Self {
            lower: deg([0.0, 0.0, -45.0, 0.0]),
            upper: deg([90.0, 90.0, 45.0, 120.0]),
        }
    }

    /// [`ArmRange::sampled`] with abduction and rotation fixed at 0: the
    /// sagittal arm's workspace, over which the sagittal model's `M_max` is
    /// taken ([`crate::decide::optimal_posture`]).
    pub fn sagittal() -> Self {
        let mut r = Self::sampled();
        r.upper[1] = T::zero();
        r.lower[2] = T::zero();
        r.upper[2] = T::zero();
        r
    }

    fn validate(&self) -> Result<(), Error> {
        finite_all(&self.lower, Input::JointAngle(0))?;
        finite_all(&self.upper, Input::JointAngle(0))?;
        for j in 0..ARM_JOINTS {
            if self.upper[j] < self.lower[j] {
                return Err(Error::OutOfRange(Input::JointAngle(j)));
            }
        }
        Ok(())
    }

    fn clamp(&self, q: &SVector<T, ARM_JOINTS>) -> SVector<T, ARM_JOINTS> {
        SVector::from_fn(|j, _| q[j].clamp(self.lower[j], self.upper[j]))
    }
}

/// Grid points per joint; 2 or more each.
pub type Grid = [usize; ARM_JOINTS];

/// ergo's default grid over [`ArmRange::sampled`]: 15° in flexion and
/// abduction, 15° in rotation, 10° at the elbow (7 × 7 × 7 × 13 = 4 459
/// points); with the refinement its maximum agrees within 1 % with a grid of
/// twice the resolution (tested).
pub const DEFAULT_GRID: Grid = [7, 7, 7, 13];

/// The result of a scan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scan<T> {
    /// The largest capacity ratio found, `M_max`.
    pub max: T,
    /// Where: arm joint angles (rad).
    pub argmax: SVector<T, ARM_JOINTS>,
    /// Evaluations of `M`, grid and refinement.
    pub evaluations: usize,
    /// Grid points where the arm was singular.
    pub singular: usize,
}

/// The capacity ratio at arm angles `qa`, or 0 where the arm is singular.
struct Evaluator<'k, 'm, T, const N: usize> {
    kin: &'k mut Kinematics<'m, T, N>,
    base: Posture<T, N>,
    side: Side,
    joints: [usize; ARM_JOINTS],
    muscles: &'k ArmMuscles<T>,
    evaluations: usize,
}

impl<T: Real, const N: usize> Evaluator<'_, '_, T, N> {
    fn ratio(&mut self, qa: &SVector<T, ARM_JOINTS>) -> Result<Option<T>, Error> {
        let mut p = self.base;
        for (c, &j) in self.joints.iter().enumerate() {
            p.q[j] = qa[c];
        }
        self.kin.update(&p)?;
        self.evaluations += 1;
        match muscular_manipulability(self.kin, self.side, self.joints, self.muscles) {
            Ok(m) => Ok(Some(m.ratio())),
            Err(Error::Singular(_)) => Ok(None),
            Err(e) => Err(e),
        }
    }
}

/// Grid point `k` (row-major, last joint fastest) of `grid` over `range`.
fn grid_point<T: Real>(range: &ArmRange<T>, grid: &Grid, mut k: usize) -> SVector<T, ARM_JOINTS> {
    let mut q = SVector::zeros();
    for j in (0..ARM_JOINTS).rev() {
        let i = k % grid[j];
        k /= grid[j];
        let t: T = nalgebra::convert(i as f64 / (grid[j] - 1) as f64);
        q[j] = range.lower[j] + (range.upper[j] - range.lower[j]) * t;
    }
    q
}

/// Scans the capacity ratio of the arm whose joints are `joints` in `kin`'s
/// model (flexion, abduction, rotation, elbow; hand on `side`), the other
/// joints held as in `base`, over `range` on `grid`, then refines the best
/// point. If `table` is not empty it receives `M` at every grid point
/// (row-major, last joint fastest; 0 where singular) and must hold exactly
/// `Π grid` values.
#[allow(clippy::too_many_arguments)]
pub fn scan<T: Real, const N: usize>(
    kin: &mut Kinematics<'_, T, N>,
    base: &Posture<T, N>,
    side: Side,
    joints: [usize; ARM_JOINTS],
    muscles: &ArmMuscles<T>,
    range: &ArmRange<T>,
    grid: &Grid,
    table: &mut [T],
) -> Result<Scan<T>, Error> {
    muscles.validate()?;
    range.validate()?;
    base.validate()?;
    let mut total = 1usize;
    for (j, &n) in grid.iter().enumerate() {
        if n < 2 {
            return Err(Error::OutOfRange(Input::JointAngle(j)));
        }
        total = total.saturating_mul(n);
    }
    if !table.is_empty() && table.len() != total {
        return Err(Error::Capacity {
            capacity: table.len(),
        });
    }
    let mut eval = Evaluator {
        kin,
        base: *base,
        side,
        joints,
        muscles,
        evaluations: 0,
    };
    let (mut best, mut argmax, mut singular) = (T::zero(), grid_point(range, grid, 0), 0);
    for k in 0..total {
        let q = grid_point(range, grid, k);
        let m = eval.ratio(&q)?;
        if m.is_none() {
            singular += 1;
        }
        let m = m.unwrap_or(T::zero());
        if let Some(slot) = table.get_mut(k) {
            *slot = m;
        }
        if m > best {
            (best, argmax) = (m, q);
        }
    }
    // Compass search from the best grid point.
    let mut step: SVector<T, ARM_JOINTS> = SVector::from_fn(|j, _| {
        (range.upper[j] - range.lower[j]) / nalgebra::convert(((grid[j] - 1) * 2) as f64)
    });
    for _ in 0..6 {
        for _ in 0..16 {
            let mut moved = false;
            for j in 0..ARM_JOINTS {
                for sign in [T::one(), -T::one()] {
                    let mut q = argmax;
                    q[j] += step[j] * sign;
                    let q = range.clamp(&q);
                    if let Some(m) = eval.ratio(&q)?
                        && m > best
                    {
                        (best, argmax, moved) = (m, q, true);
                    }
                }
            }
            if !moved {
                break;
            }
        }
        step /= real::<T>(2.0);
    }
    Ok(Scan {
        max: best,
        argmax,
        evaluations: eval.evaluations,
        singular,
    })
}

/// `M̃(q) = M(q) / M_max` read from a scan's grid table by multilinear
/// interpolation (kim2021 eq. 19), clamped to the scanned range.
#[derive(Clone, Copy, Debug)]
pub struct CapacityMap<'a, T> {
    values: &'a [T],
    range: ArmRange<T>,
    grid: Grid,
    max: T,
}

impl<'a, T: Real> CapacityMap<'a, T> {
    /// A map over the `table` that [`scan`] filled for `range` and `grid`,
    /// normalised by the scan's `max`.
    pub fn new(table: &'a [T], range: ArmRange<T>, grid: Grid, max: T) -> Result<Self, Error> {
        range.validate()?;
        let total: usize = grid.iter().product();
        if table.len() != total || grid.iter().any(|&n| n < 2) {
            return Err(Error::Capacity {
                capacity: table.len(),
            });
        }
        if !(max > T::zero()) {
            return Err(Error::NotPositive(Input::Muscle("max", 0)));
        }
        Ok(Self {
            values: table,
            range,
            grid,
            max,
        })
    }

    /// `M̃` at arm angles `qa`.
    pub fn normalized(&self, qa: &SVector<T, ARM_JOINTS>) -> Result<T, Error> {
        finite_all(qa, Input::JointAngle(0))?;
        let q = self.range.clamp(qa);
        let mut base = [0usize; ARM_JOINTS];
        let mut frac = [T::zero(); ARM_JOINTS];
        for j in 0..ARM_JOINTS {
            let span = self.range.upper[j] - self.range.lower[j];
            let cells: T = nalgebra::convert((self.grid[j] - 1) as f64);
            let x = if span > T::zero() {
                (q[j] - self.range.lower[j]) / span * cells
            } else {
                T::zero()
            };
            let i = nalgebra::try_convert::<T, f64>(x.floor()).unwrap_or(0.0) as usize;
            let i = i.min(self.grid[j] - 2);
            base[j] = i;
            frac[j] = x - nalgebra::convert::<f64, T>(i as f64);
        }
        let mut sum = T::zero();
        for corner in 0..(1 << ARM_JOINTS) {
            let mut weight = T::one();
            let mut k = 0;
            for j in 0..ARM_JOINTS {
                let up = (corner >> j) & 1;
                weight *= if up == 1 { frac[j] } else { T::one() - frac[j] };
                k = k * self.grid[j] + base[j] + up;
            }
            sum += weight * self.values[k];
        }
        Ok(sum / self.max)
    }
}
