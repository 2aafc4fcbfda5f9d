//! The support polygon of the feet (kim2021 eq. 11, 14).
//!
//! The convex hull of the sole corners of the feet in contact, in the ground
//! plane, with the signed distance of a point to it and its half-plane form
//! `A p ≤ b`, the linear constraint of eq. 14 that keeps the CoP inside.
//!
//! ```
//! use ergo_core::observe::polygon::SupportPolygon;
//! use nalgebra::Vector2;
//!
//! let points = [(0.0, 0.0), (0.3, 0.0), (0.3, 0.2), (0.0, 0.2), (0.1, 0.1)].map(|(x, y)| Vector2::new(x, y));
//! let hull = SupportPolygon::<f64>::hull(&points)?;
//! assert_eq!(hull.vertices().len(), 4);
//! assert!((hull.signed_distance(&Vector2::new(0.1, 0.1)) + 0.1).abs() < 1e-12); // inside, 0.1 m from an edge
//! assert!((hull.signed_distance(&Vector2::new(0.4, 0.1)) - 0.1).abs() < 1e-12); // outside
//! assert_eq!(hull.half_planes().len(), 4); // n · p ≤ b for the optimiser
//! # Ok::<(), ergo_core::Error>(())
//! ```

use heapless::Vec;
use nalgebra::{Vector2, Vector3};

use crate::Real;
use crate::body::Side;
use crate::body::kinematics::Kinematics;
use crate::error::{Error, Input, finite_all};
use crate::observe::cop::Stance;

/// One side of the polygon: `normal · p ≤ offset`, with an outward unit normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfPlane<T> {
    /// Outward unit normal.
    pub normal: Vector2<T>,
    /// Offset `b`: the normal's dot product with any point of the edge.
    pub offset: T,
}

/// A convex polygon of at most `K` vertices, counter-clockwise.
#[derive(Clone, Debug, PartialEq)]
pub struct SupportPolygon<T, const K: usize = 8> {
    vertices: Vec<Vector2<T>, K>,
}

fn cross<T: Real>(o: &Vector2<T>, a: &Vector2<T>, b: &Vector2<T>) -> T {
    (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
}

impl<T: Real, const K: usize> SupportPolygon<T, K> {
    /// The convex hull of `points` (Andrew's monotone chain, O(n²) sort of at
    /// most `K` points). Fails on more than `K` points, non-finite points, or
    /// a hull without area.
    pub fn hull(points: &[Vector2<T>]) -> Result<Self, Error> {
        let mut sorted: Vec<Vector2<T>, K> = Vec::new();
        for p in points {
            finite_all(p, Input::SupportPoint)?;
            sorted
                .push(*p)
                .map_err(|_| Error::Capacity { capacity: K })?;
        }
        for i in 1..sorted.len() {
            let mut j = i;
            while j > 0 && (sorted[j].x, sorted[j].y) < (sorted[j - 1].x, sorted[j - 1].y) {
                sorted.swap(j, j - 1);
                j -= 1;
            }
        }
        let chain = |iter: &mut dyn Iterator<Item = &Vector2<T>>| {
            let mut c: Vec<Vector2<T>, K> = Vec::new();
            for p in iter {
                while c.len() >= 2 && cross(&c[c.len() - 2], &c[c.len() - 1], p) <= T::zero() {
                    c.pop();
                }
                // Cannot overflow: the chain holds at most the input points.
                let _ = c.push(*p);
            }
            c.pop();
            c
        };
        let lower = chain(&mut sorted.iter());
        let upper = chain(&mut sorted.iter().rev());
        let mut vertices: Vec<Vector2<T>, K> = Vec::new();
        for p in lower.iter().chain(upper.iter()) {
            vertices
                .push(*p)
                .map_err(|_| Error::Capacity { capacity: K })?;
        }
        let polygon = Self { vertices };
        if polygon.vertices.len() < 3 || !(polygon.area() > T::zero()) {
            return Err(Error::DegenerateSupport);
        }
        Ok(polygon)
    }

    /// The polygon of the soles of the feet in `stance`: each sole is the
    /// rectangle from heel to toe, `half_width` to either side of the line
    /// between them, projected on the ground plane.
    pub fn of_feet<const N: usize>(
        kin: &Kinematics<'_, T, N>,
        stance: Stance,
    ) -> Result<Self, Error> {
        let mut corners: Vec<Vector2<T>, 8> = Vec::new();
        let sides: &[Side] = match stance {
            Stance::Single(Side::Left) => &[Side::Left],
            Stance::Single(Side::Right) => &[Side::Right],
            Stance::Double => &Side::BOTH,
        };
        for &side in sides {
            let (heel, toe) = kin.heel_toe(side)?;
            let w = kin.model().foot(side)?.half_width;
            let flat = |v: Vector3<T>| Vector2::new(v.x, v.y);
            let (h, t) = (flat(heel), flat(toe));
            let along = t - h;
            let len = along.norm();
            if !(len > T::default_epsilon()) {
                return Err(Error::DegenerateSupport);
            }
            let lateral = Vector2::new(-along.y, along.x) * (w / len);
            for c in [h + lateral, h - lateral, t + lateral, t - lateral] {
                corners
                    .push(c)
                    .map_err(|_| Error::Capacity { capacity: 8 })?;
            }
        }
        Self::hull(&corners)
    }

    /// The vertices, counter-clockwise.
    pub fn vertices(&self) -> &[Vector2<T>] {
        &self.vertices
    }

    fn edges(&self) -> impl Iterator<Item = (Vector2<T>, Vector2<T>)> + '_ {
        let n = self.vertices.len();
        (0..n).map(move |i| (self.vertices[i], self.vertices[(i + 1) % n]))
    }

    /// The area (shoelace formula).
    pub fn area(&self) -> T {
        let twice = self
            .edges()
            .fold(T::zero(), |s, (a, b)| s + a.x * b.y - a.y * b.x);
        twice / (T::one() + T::one())
    }

    /// The half-planes `n_i · p ≤ b_i`, one per edge (kim2021 eq. 14).
    pub fn half_planes(&self) -> Vec<HalfPlane<T>, K> {
        let mut out = Vec::new();
        for (a, b) in self.edges() {
            let d = b - a;
            let normal = Vector2::new(d.y, -d.x) / d.norm();
            // At most one half-plane per vertex: never overflows.
            let _ = out.push(HalfPlane {
                normal,
                offset: normal.dot(&a),
            });
        }
        out
    }

    /// Signed distance from `p` to the boundary: negative inside (minus the
    /// distance to the nearest edge), positive outside (the Euclidean
    /// distance to the polygon).
    pub fn signed_distance(&self, p: &Vector2<T>) -> T {
        let mut inside = -T::max_value().unwrap_or(T::one());
        let mut outside = T::max_value().unwrap_or(T::one());
        let mut is_inside = true;
        for (a, b) in self.edges() {
            let d = b - a;
            let len = d.norm();
            let normal = Vector2::new(d.y, -d.x) / len;
            let h = normal.dot(&(p - a));
            if h > T::zero() {
                is_inside = false;
            }
            inside = inside.max(h);
            let t = ((p - a).dot(&d) / (len * len)).clamp(T::zero(), T::one());
            outside = outside.min((p - (a + d * t)).norm());
        }
        if is_inside { inside } else { outside }
    }
}
