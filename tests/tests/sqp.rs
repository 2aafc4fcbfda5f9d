//! The generic SQP (`ergo_core::decide::sqp`) on small problems with known
//! solutions, one per status: bounds only (the Newton step and, at an
//! active bound, the QP), a linear and a curved constraint, an infeasible
//! pair of rows, a spent budget; a run split over calls takes the same
//! iterates; trial points the model cannot evaluate are rejected steps,
//! not errors; bad settings are refused by name.

use ergo_core::decide::qp;
use ergo_core::decide::sqp::{Hessian, Iterate, Nlp, Rows, Settings, Sqp, Status};
use ergo_core::{Error, Input};
use nalgebra::{SMatrix, SVector, Vector2};

/// Which problem over `q ∈ ℝ²`.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    /// Rosenbrock's function as least squares, `r = (10 (q₁ − q₀²), 1 − q₀)`.
    Rosenbrock,
    /// `½‖q − (2, 0)‖²` on the unit circle `q₀² + q₁² = 1`.
    Circle,
    /// `½‖q‖²` with `q₀ + q₁ ≥ 1`.
    HalfPlane,
    /// `½‖q‖²` with `q₀ ≥ 1` and `q₀ ≤ −1`.
    Contradiction,
}

struct Toy {
    kind: Kind,
    /// The model cannot be evaluated where `q₀` exceeds this.
    refuse_beyond: f64,
    lower: Vector2<f64>,
    upper: Vector2<f64>,
    rows: Rows<f64, 2>,
    evaluations: usize,
}

#[derive(Clone, Copy, Debug)]
struct Point {
    q: Vector2<f64>,
    c: Vector2<f64>,
}

impl Iterate<f64, 2, 2> for Point {
    fn q(&self) -> &Vector2<f64> {
        &self.q
    }

    fn rows(&self) -> &Vector2<f64> {
        &self.c
    }
}

impl Toy {
    fn new(kind: Kind) -> Self {
        let mut rows = Rows::new();
        match kind {
            Kind::Rosenbrock => {}
            Kind::Circle => rows.push(1.0, 1.0).expect("row"),
            Kind::HalfPlane => rows.push(1.0, f64::INFINITY).expect("row"),
            Kind::Contradiction => {
                rows.push(1.0, f64::INFINITY).expect("row");
                rows.push(f64::NEG_INFINITY, -1.0).expect("row");
            }
        }
        Self {
            kind,
            refuse_beyond: f64::INFINITY,
            lower: Vector2::repeat(-2.0),
            upper: Vector2::repeat(2.0),
            rows,
            evaluations: 0,
        }
    }

    /// The residuals of the least-squares objective and their Jacobian.
    fn residuals(&self, q: &Vector2<f64>) -> (Vector2<f64>, SMatrix<f64, 2, 2>) {
        match self.kind {
            Kind::Rosenbrock => (
                Vector2::new(10.0 * (q.y - q.x * q.x), 1.0 - q.x),
                SMatrix::<f64, 2, 2>::new(-20.0 * q.x, 10.0, -1.0, 0.0),
            ),
            Kind::Circle => (q - Vector2::new(2.0, 0.0), SMatrix::identity()),
            Kind::HalfPlane | Kind::Contradiction => (*q, SMatrix::identity()),
        }
    }
}

impl Nlp<f64, 2, 2> for Toy {
    type Point = Point;

    fn evaluate(&mut self, q: &Vector2<f64>) -> Result<Point, Error> {
        self.evaluations += 1;
        if q.x > self.refuse_beyond {
            return Err(Error::NotConverged);
        }
        let c = match self.kind {
            Kind::Rosenbrock => Vector2::zeros(),
            Kind::Circle => Vector2::new(q.norm_squared(), 0.0),
            Kind::HalfPlane => Vector2::new(q.x + q.y, 0.0),
            Kind::Contradiction => Vector2::new(q.x, q.x),
        };
        Ok(Point { q: *q, c })
    }

    fn objective(&self, x: &Point) -> f64 {
        0.5 * self.residuals(&x.q).0.norm_squared()
    }

    fn linearise(
        &mut self,
        x: &Point,
        hessian: Option<&mut SMatrix<f64, 2, 2>>,
    ) -> Result<(Vector2<f64>, SMatrix<f64, 2, 2>), Error> {
        let (r, j) = self.residuals(&x.q);
        if let Some(h) = hessian {
            *h = j.tr_mul(&j);
        }
        let g = match self.kind {
            Kind::Rosenbrock => SMatrix::zeros(),
            Kind::Circle => SMatrix::<f64, 2, 2>::new(2.0 * x.q.x, 2.0 * x.q.y, 0.0, 0.0),
            Kind::HalfPlane => SMatrix::<f64, 2, 2>::new(1.0, 1.0, 0.0, 0.0),
            Kind::Contradiction => SMatrix::<f64, 2, 2>::new(1.0, 0.0, 1.0, 0.0),
        };
        Ok((j.tr_mul(&r), g))
    }

    fn lower(&self) -> &Vector2<f64> {
        &self.lower
    }

    fn upper(&self) -> &Vector2<f64> {
        &self.upper
    }

    fn rows(&self) -> &Rows<f64, 2> {
        &self.rows
    }

    fn evaluations(&self) -> usize {
        self.evaluations
    }
}

fn settings(hessian: Hessian) -> Settings<f64> {
    Settings {
        step_tolerance: 1e-10,
        optimality_tolerance: 1e-14,
        feasibility_tolerance: 1e-9,
        trust_radius: 0.5,
        damping: 1e-10,
        max_backtracks: 10,
        max_penalty: 1e4,
        hessian,
        qp: qp::Settings::default(),
    }
}

/// Solves `toy` from `q0` with at most `cap` iterations.
fn solve(
    toy: &mut Toy,
    hessian: Hessian,
    q0: [f64; 2],
    cap: usize,
) -> ergo_core::decide::sqp::Outcome<f64, Point> {
    let mut sqp = Sqp::new(settings(hessian)).expect("settings");
    let x0 = toy.evaluate(&SVector::from(q0)).expect("x0");
    sqp.solve(toy, x0, cap)
}

#[test]
fn bounds_only_reach_the_minimum_or_the_active_bound() {
    for hessian in [Hessian::Model, Hessian::Bfgs] {
        let mut toy = Toy::new(Kind::Rosenbrock);
        let out = solve(&mut toy, hessian, [-1.2, 1.0], 200);
        assert_eq!(out.status, Status::Converged, "{hessian:?} {:?}", out.info);
        assert!(
            (out.x.q - Vector2::new(1.0, 1.0)).amax() < 1e-6,
            "{}",
            out.x.q
        );
        assert_eq!(out.info.evaluations, toy.evaluations);
    }
    // With q₀ ≤ ½ the minimum is on the bound, (½, ¼): the QP holds it.
    let mut toy = Toy::new(Kind::Rosenbrock);
    toy.upper.x = 0.5;
    let out = solve(&mut toy, Hessian::Model, [-1.2, 1.0], 200);
    assert_eq!(out.status, Status::Converged, "{:?}", out.info);
    assert!(
        (out.x.q - Vector2::new(0.5, 0.25)).amax() < 1e-6,
        "{}",
        out.x.q
    );
}

#[test]
fn constraints_hold_at_the_optimum() {
    // A curved row needs the constraints' curvature: BFGS.
    let mut toy = Toy::new(Kind::Circle);
    let out = solve(&mut toy, Hessian::Bfgs, [0.0, 1.5], 100);
    assert_eq!(out.status, Status::Converged, "{:?}", out.info);
    assert!(
        (out.x.q - Vector2::new(1.0, 0.0)).amax() < 1e-6,
        "{}",
        out.x.q
    );
    assert!(out.info.feasible && out.info.violation <= 1e-9);
    for hessian in [Hessian::Model, Hessian::Bfgs] {
        let mut toy = Toy::new(Kind::HalfPlane);
        let out = solve(&mut toy, hessian, [-1.0, -1.0], 100);
        assert_eq!(out.status, Status::Converged, "{hessian:?} {:?}", out.info);
        assert!(
            (out.x.q - Vector2::new(0.5, 0.5)).amax() < 1e-6,
            "{}",
            out.x.q
        );
    }
}

#[test]
fn contradictory_rows_are_infeasible() {
    let mut toy = Toy::new(Kind::Contradiction);
    let out = solve(&mut toy, Hessian::Bfgs, [0.3, 0.0], 50);
    assert_eq!(out.status, Status::Infeasible, "{:?}", out.info);
    assert!(!out.info.feasible && out.info.violation > 0.5);
}

#[test]
fn a_spent_budget_returns_the_best_feasible_iterate() {
    let mut toy = Toy::new(Kind::Rosenbrock);
    let out = solve(&mut toy, Hessian::Model, [-1.2, 1.0], 3);
    assert_eq!(out.status, Status::BudgetExhausted);
    assert_eq!(out.info.iterations, 3);
    let x0 = toy.evaluate(&Vector2::new(-1.2, 1.0)).expect("x0");
    assert!(toy.objective(&out.x) < toy.objective(&x0));
}

#[test]
fn a_run_split_over_calls_takes_the_same_iterates() {
    for kind in [Kind::Rosenbrock, Kind::Circle] {
        let mut toy = Toy::new(kind);
        let whole = solve(&mut toy, Hessian::Bfgs, [0.2, 1.5], 100);
        let mut toy = Toy::new(kind);
        let mut sqp = Sqp::new(settings(Hessian::Bfgs)).expect("settings");
        let x0 = toy.evaluate(&Vector2::new(0.2, 1.5)).expect("x0");
        let mut run = sqp.begin(x0, 100);
        let mut calls = 0;
        let out = loop {
            calls += 1;
            assert!(calls <= 100);
            if let Some(out) = sqp.step(&mut toy, &mut run, 1) {
                break out;
            }
            assert_eq!(run.iterations(), calls);
        };
        assert_eq!(format!("{out:?}"), format!("{whole:?}"), "{kind:?}");
    }
}

#[test]
fn bad_settings_are_refused_by_name() {
    let bad = |s: Settings<f64>| Sqp::<f64, 2, 2>::new(s).err();
    let good = settings(Hessian::Model);
    assert_eq!(
        bad(Settings {
            trust_radius: 0.0,
            ..good
        }),
        Some(Error::OutOfRange(Input::Optimiser("trust_radius")))
    );
    assert_eq!(
        bad(Settings {
            damping: f64::NAN,
            ..good
        }),
        Some(Error::OutOfRange(Input::Optimiser("damping")))
    );
    let mut rows = Rows::<f64, 1>::new();
    rows.push(0.0, 1.0).expect("row");
    assert_eq!(rows.push(0.0, 1.0), Err(Error::Capacity { capacity: 1 }));
}

#[test]
fn trial_points_the_model_cannot_evaluate_are_rejected_steps() {
    // Rosenbrock's minimum (1, 1) lies where the model fails: the iterates
    // stay where it can be evaluated and the run ends in a status.
    for hessian in [Hessian::Model, Hessian::Bfgs] {
        let mut toy = Toy::new(Kind::Rosenbrock);
        toy.refuse_beyond = 0.5;
        let out = solve(&mut toy, hessian, [-1.2, 1.0], 200);
        assert!(out.x.q.x <= 0.5, "{:?}", out.x.q);
        assert!(
            matches!(
                out.status,
                Status::Stalled | Status::Converged | Status::BudgetExhausted
            ),
            "{:?}",
            out.status
        );
        // It got as far as the model allows: close to the valley at q₀ = 0.5.
        assert!(out.x.q.x > 0.3, "{:?} {:?}", out.x.q, out.status);
    }
}
