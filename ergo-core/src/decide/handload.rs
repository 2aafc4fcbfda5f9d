//! The hand-load QP of vanderspaa2020 (eq. 1, Table II): the smallest hand
//! forces that hold an object in static balance.
//!
//! Every contact `i` (a human or robot hand on the object) exerts a normal
//! force `F_N,i` along the inward surface normal `n_i` and tangential forces
//! `F_T1,i`, `F_T2,i` along two tangents; the object receives
//! `f_i = F_N n_i + F_T1 t1_i + F_T2 t2_i` at the contact point `p_i`.
//!
//! ```text
//! min  Σ_i F_N,i² + F_T1,i² + F_T2,i²                          (1)
//! s.t. −F_maxPull,i ≤ F_N,i ≤ F_maxPush,i                       (1a)
//!      |F_Tk,i| ≤ μ_i F_N,i / √2,  k = 1, 2                     (1b)
//!      Σ_i f_i = (0, 0, m g),  Σ_i (p_i − c) × f_i = 0          (1c, 1d)
//! ```
//!
//! Two linearisations, both on the safe side:
//! - the friction cone `‖F_T‖ ≤ μ |F_N|` becomes the pyramid inscribed in it
//!   for a pushing contact; a contact that pulls (`F_N < 0`, allowed only if
//!   its pulling limit is non-zero) gets no tangential force;
//! - (1a) bounds the force magnitude through `√(F_max² − F_maxT²)`; ergo
//!   bounds the normal component by the limit itself.
//!
//! The defaults are Table II: pulling limits 0 N, pushing 98.1 N (human) and
//! 137.3 N (robot), μ = 1.1, a 10 kg box. The problem goes to
//! [`crate::decide::qp::QpSolver`] with `N = 3K` variables and `M = 6 + 4K` rows for
//! `K` contacts (aliases [`HandLoad2`], [`HandLoad4`], [`HandLoad8`]).
//!
//! Outcomes follow the crate's rule (see the crate docs): bad contacts or
//! object data are a [`HandLoadError`] from [`HandLoad::new`] or
//! [`HandLoad::update`]; [`HandLoad::solve`] always answers a
//! [`HandLoadSolution`], whose QP [`Status`] says whether a distribution
//! was found (`Infeasible`: none within the limits balances the object).

use core::fmt;

use nalgebra::{Isometry3, SMatrix, SVector, Vector3};

use crate::Real;
use crate::decide::qp::{Info, QpError, QpSolver, Settings, Status};
use crate::real;

/// One contact of a hand on the object, in the object's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact<T> {
    /// Contact point (m).
    pub point: Vector3<T>,
    /// Surface normal pointing into the object (normalised).
    pub normal: Vector3<T>,
    /// Largest pushing force (N).
    pub max_push: T,
    /// Largest pulling force (N).
    pub max_pull: T,
    /// Friction coefficient μ.
    pub friction: T,
}

impl<T: Real> Contact<T> {
    /// A human hand with Table II's limits: push 98.1 N, pull 0 N, μ = 1.1.
    pub fn human(point: Vector3<T>, normal: Vector3<T>) -> Self {
        Self {
            point,
            normal,
            max_push: real(98.1),
            max_pull: T::zero(),
            friction: real(1.1),
        }
    }

    /// A robot hand with Table II's limits: push 137.3 N, pull 0 N, μ = 1.1.
    pub fn robot(point: Vector3<T>, normal: Vector3<T>) -> Self {
        Self {
            max_push: real(137.3),
            ..Self::human(point, normal)
        }
    }
}

/// The force one contact applies to the object.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactForce<T> {
    /// Normal force `F_N` (N, positive pushing).
    pub normal: T,
    /// Tangential forces `F_T1`, `F_T2` (N).
    pub tangential: [T; 2],
    /// The force on the object in world axes (N).
    pub force: Vector3<T>,
}

/// Why the hand-load problem refused its data.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum HandLoadError {
    /// The sizes do not fit `N = 3K`, `M = 6 + 4K`.
    Size,
    /// Bad data of contact `i` (a non-finite point or normal, a zero
    /// normal, a negative limit or friction).
    BadContact(usize),
    /// Bad object data (a non-positive or non-finite mass or gravity, a
    /// non-finite centre of mass).
    BadObject,
    /// The QP refused its data.
    Qp(QpError),
}

impl fmt::Display for HandLoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            HandLoadError::Size => f.write_str("sizes do not fit N = 3K, M = 6 + 4K"),
            HandLoadError::BadContact(i) => write!(f, "contact {i} is invalid"),
            HandLoadError::BadObject => f.write_str("object mass, gravity or CoM is invalid"),
            HandLoadError::Qp(e) => write!(f, "QP: {e}"),
        }
    }
}

impl core::error::Error for HandLoadError {}

/// The outcome of [`HandLoad::solve`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[must_use = "the status says whether the object is balanced"]
pub struct HandLoadSolution<T, const K: usize> {
    /// How the QP ended: [`Status::Solved`] (the forces balance the object
    /// within the limits, to the QP's tolerances), [`Status::Infeasible`]
    /// (no distribution within the limits balances it), or a stop of the
    /// solver ([`Status::MaxIterations`], [`Status::NumericalError`], …).
    pub status: Status,
    /// The force of every contact, when `status` is [`Status::Solved`].
    pub forces: Option<[ContactForce<T>; K]>,
    /// The QP's iterations, residuals and objective.
    pub info: Info<T>,
}

/// The hand-load problem for `K` contacts, `N = 3K`, `M = 6 + 4K`.
#[derive(Clone, Debug)]
pub struct HandLoad<T, const K: usize, const N: usize, const M: usize> {
    solver: QpSolver<T, N, M>,
    bases: [[Vector3<T>; 3]; K],
}

/// Two contacts.
pub type HandLoad2<T> = HandLoad<T, 2, 6, 14>;
/// Four contacts.
pub type HandLoad4<T> = HandLoad<T, 4, 12, 22>;
/// Eight contacts.
pub type HandLoad8<T> = HandLoad<T, 8, 24, 38>;

impl<T: Real, const K: usize, const N: usize, const M: usize> HandLoad<T, K, N, M> {
    /// The problem for an object of `mass` (kg) with its CoM at `com` (object
    /// frame), posed at `pose` in the world, held at `contacts` (object
    /// frame), under gravity `g` along −z of the world.
    pub fn new(
        pose: &Isometry3<T>,
        com: &Vector3<T>,
        mass: T,
        g: T,
        contacts: &[Contact<T>; K],
    ) -> Result<Self, HandLoadError> {
        let p = Problem::build(pose, com, mass, g, contacts)?;
        let mut a = SMatrix::zeros();
        p.write_rows(contacts, &mut a);
        let solver = QpSolver::new(
            &hessian(),
            &SVector::zeros(),
            &p.lower,
            &p.upper,
            &a,
            &p.row_lower,
            &p.row_upper,
            Settings::default(),
        )
        .map_err(HandLoadError::Qp)?;
        Ok(Self {
            solver,
            bases: p.bases,
        })
    }

    /// Rebuilds the problem in place (same arguments as [`HandLoad::new`]),
    /// keeping the solver's workspace and its working set, so that the next
    /// [`HandLoad::solve`] warm-starts from the previous contact state. On
    /// error the previous problem is kept.
    ///
    /// ```
    /// use ergo_core::decide::handload::{Contact, HandLoad2};
    /// use nalgebra::{Isometry3, Vector3};
    ///
    /// // A box squeezed between two hands at y = ±0.15 m.
    /// let hand = |y: f64| {
    ///     Contact::human(Vector3::new(0.0, y, 0.0), Vector3::new(0.0, -y.signum(), 0.0))
    /// };
    /// let contacts = [hand(0.15), hand(-0.15)];
    /// let pose = Isometry3::identity();
    /// let mut load = HandLoad2::new(&pose, &Vector3::zeros(), 5.0, 9.81, &contacts)?;
    /// let _ = load.solve();
    /// load.update(&pose, &Vector3::zeros(), 6.0, 9.81, &contacts)?;
    /// let forces = load.solve().forces.expect("balanced");
    /// let total = forces[0].force + forces[1].force;
    /// assert!((total.z - 6.0 * 9.81).abs() < 1e-9);
    /// # Ok::<(), ergo_core::decide::handload::HandLoadError>(())
    /// ```
    pub fn update(
        &mut self,
        pose: &Isometry3<T>,
        com: &Vector3<T>,
        mass: T,
        g: T,
        contacts: &[Contact<T>; K],
    ) -> Result<(), HandLoadError> {
        let p = Problem::build(pose, com, mass, g, contacts)?;
        // The objective (1) never changes: only the rows move, rewritten in
        // the solver's own `A` (the entries outside the pattern stay zero).
        self.solver
            .edit_rows(|a| p.write_rows(contacts, a))
            .and_then(|()| {
                self.solver.update_linear(
                    &SVector::zeros(),
                    &p.lower,
                    &p.upper,
                    &p.row_lower,
                    &p.row_upper,
                )
            })
            .map_err(HandLoadError::Qp)?;
        self.bases = p.bases;
        Ok(())
    }

    /// Drops the solver's working set: the next [`HandLoad::solve`] starts
    /// cold (from the balance equalities alone).
    pub fn reset(&mut self) {
        self.solver.reset();
    }

    /// Solves for the forces of every contact: always a status, never an
    /// error (the data were checked when they were set).
    pub fn solve(&mut self) -> HandLoadSolution<T, K> {
        let status = self.solver.solve();
        HandLoadSolution {
            status,
            forces: (status == Status::Solved).then(|| self.forces()),
            info: *self.solver.info(),
        }
    }

    /// The contact forces of the QP's solution.
    fn forces(&self) -> [ContactForce<T>; K] {
        let x = self.solver.solution();
        core::array::from_fn(|i| {
            let (n, t1, t2) = (x[3 * i], x[3 * i + 1], x[3 * i + 2]);
            let [bn, b1, b2] = self.bases[i];
            ContactForce {
                normal: n,
                tangential: [t1, t2],
                force: bn * n + b1 * t1 + b2 * t2,
            }
        })
    }

    /// The underlying QP (its info, working set, …).
    pub fn solver(&self) -> &QpSolver<T, N, M> {
        &self.solver
    }
}

/// The data of (1): contact bases and their moments (the columns of
/// 1c, 1d), bounds of (1a) and (1b–1d).
struct Problem<T, const K: usize, const N: usize, const M: usize> {
    bases: [[Vector3<T>; 3]; K],
    moments: [[Vector3<T>; 3]; K],
    lower: SVector<T, N>,
    upper: SVector<T, N>,
    row_lower: SVector<T, M>,
    row_upper: SVector<T, M>,
}

impl<T: Real, const K: usize, const N: usize, const M: usize> Problem<T, K, N, M> {
    /// Validates the data and computes (1), except the rows themselves
    /// ([`Problem::write_rows`]); every entry they take is checked finite,
    /// so that writing them cannot fail.
    fn build(
        pose: &Isometry3<T>,
        com: &Vector3<T>,
        mass: T,
        g: T,
        contacts: &[Contact<T>; K],
    ) -> Result<Self, HandLoadError> {
        if N != 3 * K || M != 6 + 4 * K {
            return Err(HandLoadError::Size);
        }
        let object_ok = mass > T::zero() && mass.is_finite() && g > T::zero() && g.is_finite();
        if !(object_ok && com.iter().all(|x| x.is_finite())) {
            return Err(HandLoadError::BadObject);
        }
        let c = pose * nalgebra::Point3::from(*com);
        let mut bases = [[Vector3::zeros(); 3]; K];
        let mut moments = [[Vector3::zeros(); 3]; K];
        let mut lower = SVector::<T, N>::repeat(-(T::one() / T::zero()));
        let mut upper = SVector::<T, N>::repeat(T::one() / T::zero());
        let mut row_lower = SVector::<T, M>::repeat(-(T::one() / T::zero()));
        let mut row_upper = SVector::<T, M>::zeros();
        for (i, contact) in contacts.iter().enumerate() {
            let finite = contact
                .point
                .iter()
                .chain(contact.normal.iter())
                .all(|x| x.is_finite());
            let norm = contact.normal.norm();
            let limits = [contact.max_push, contact.max_pull, contact.friction];
            if !finite
                || !(norm > T::zero())
                || !limits.iter().all(|x| *x >= T::zero() && x.is_finite())
            {
                return Err(HandLoadError::BadContact(i));
            }
            let n = pose.rotation * (contact.normal / norm);
            let (t1, t2) = tangents(&n);
            bases[i] = [n, t1, t2];
            let arm = pose * nalgebra::Point3::from(contact.point) - c;
            moments[i] = bases[i].map(|dir| arm.cross(&dir));
            if !moments[i].iter().all(|m| m.iter().all(|x| x.is_finite())) {
                return Err(HandLoadError::BadContact(i));
            }
            lower[3 * i] = -contact.max_pull;
            upper[3 * i] = contact.max_push;
        }
        let weight = mass * g;
        for r in 0..6 {
            row_lower[r] = if r == 2 { weight } else { T::zero() };
            row_upper[r] = row_lower[r];
        }
        Ok(Self {
            bases,
            moments,
            lower,
            upper,
            row_lower,
            row_upper,
        })
    }

    /// Writes the rows of (1b–1d) into `a`: the balance rows (1c, 1d) in
    /// every column, and in each friction row its two entries,
    /// `±√2 F_Tk − μ F_N ≤ 0` for `|F_Tk| ≤ μ F_N / √2`. Every other entry
    /// of `a` is zero and stays untouched.
    fn write_rows(&self, contacts: &[Contact<T>; K], a: &mut SMatrix<T, M, N>) {
        let sqrt2: T = real(core::f64::consts::SQRT_2);
        for (i, contact) in contacts.iter().enumerate() {
            for k in 0..3 {
                let (dir, moment) = (self.bases[i][k], self.moments[i][k]);
                let mut column = a.column_mut(3 * i + k);
                for r in 0..3 {
                    column[r] = dir[r];
                    column[3 + r] = moment[r];
                }
            }
            for k in 0..2 {
                for (j, sign) in [T::one(), -T::one()].into_iter().enumerate() {
                    let row = 6 + 4 * i + 2 * k + j;
                    a[(row, 3 * i)] = -contact.friction;
                    a[(row, 3 * i + 1 + k)] = sign * sqrt2;
                }
            }
        }
    }
}

/// The objective (1), `½ xᵀ (2I) x`.
fn hessian<T: Real, const N: usize>() -> SMatrix<T, N, N> {
    SMatrix::identity() * real::<T>(2.0)
}

/// Two unit tangents completing the unit normal `n` to a right-handed basis.
fn tangents<T: Real>(n: &Vector3<T>) -> (Vector3<T>, Vector3<T>) {
    // The coordinate axis least aligned with n.
    let k = (0..3)
        .min_by(|&a, &b| {
            n[a].abs()
                .partial_cmp(&n[b].abs())
                .unwrap_or(core::cmp::Ordering::Equal)
        })
        .unwrap_or(0);
    let e = Vector3::ith(k, T::one());
    let t1 = (e - n * n.dot(&e)).normalize();
    (t1, n.cross(&t1))
}
