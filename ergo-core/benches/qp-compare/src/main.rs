//! ergo's QP solver beside Clarabel, OSQP and QuadProg++ (all native, in
//! this process) on the same problems; it also writes the problems to
//! `out/problems.json` for `daqp_times.py`, which times DAQP through its
//! Python package with DAQP's own reported setup and solve times.
//!
//! `cargo run --release` in this folder (or `../compare_qp.sh`).

use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, ZeroConeT};
use ergo_core::decide::handload::{Contact, HandLoad};
use ergo_core::decide::qp::{QpSolver, Settings, Status};
use ergo_tests::random_qp::{Rng, generate};
use nalgebra::{Isometry3, SMatrix, SVector, Translation3, UnitQuaternion, Vector3};
use serde_json::json;

/// A problem in plain arrays: min ½xᵀHx + fᵀx, xl ≤ x ≤ xu, bl ≤ Ax ≤ bu.
#[derive(Clone)]
struct Dense {
    n: usize,
    h: Vec<Vec<f64>>,
    f: Vec<f64>,
    xl: Vec<f64>,
    xu: Vec<f64>,
    a: Vec<Vec<f64>>,
    bl: Vec<f64>,
    bu: Vec<f64>,
}

impl Dense {
    fn from_ergo<const N: usize, const M: usize>(qp: &QpSolver<f64, N, M>) -> Self {
        let (h, f, l, u, a, bl, bu) = qp.problem();
        Self {
            n: N,
            h: (0..N).map(|i| (0..N).map(|j| h[(i, j)]).collect()).collect(),
            f: f.iter().copied().collect(),
            xl: l.iter().copied().collect(),
            xu: u.iter().copied().collect(),
            a: (0..M).map(|i| (0..N).map(|j| a[(i, j)]).collect()).collect(),
            bl: bl.iter().copied().collect(),
            bu: bu.iter().copied().collect(),
        }
    }

    /// Every constraint as a row (general rows, then the bounds).
    fn all_rows(&self) -> Vec<(Vec<f64>, f64, f64)> {
        let mut rows: Vec<_> = (0..self.a.len()).map(|i| (self.a[i].clone(), self.bl[i], self.bu[i])).collect();
        for j in 0..self.n {
            if self.xl[j].is_finite() || self.xu[j].is_finite() {
                let mut e = vec![0.0; self.n];
                e[j] = 1.0;
                rows.push((e, self.xl[j], self.xu[j]));
            }
        }
        rows
    }
}

/// Median, p99 and maximum of durations (µs), and the median of a count.
fn stats(mut t: Vec<f64>) -> (f64, f64, f64) {
    t.sort_by(f64::total_cmp);
    let at = |q: f64| t[((t.len() - 1) as f64 * q).round() as usize];
    (at(0.5), at(0.99), t[t.len() - 1])
}

fn median(mut v: Vec<usize>) -> usize {
    v.sort_unstable();
    v[v.len() / 2]
}

struct Row {
    case: String,
    solver: &'static str,
    times: Vec<f64>,
    iterations: Vec<usize>,
    error: f64,
    failures: usize,
    /// Solves within 1e-6 of the reference.
    within: usize,
}

fn print(rows: &[Row]) {
    println!("| case | solver | median µs | p99 µs | max µs | iterations (median) | max error | failures |");
    println!("|---|---|---:|---:|---:|---:|---:|---:|");
    for r in rows {
        let (m, p, x) = stats(r.times.clone());
        println!(
            "| {} | {} | {m:.2} | {p:.2} | {x:.2} | {} | {:.1e} | {} |",
            r.case,
            r.solver,
            median(r.iterations.clone()),
            r.error,
            r.failures
        );
    }
}

fn rel_error(x: &[f64], reference: &[f64]) -> f64 {
    let scale = 1.0 + reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    x.iter().zip(reference).fold(0.0f64, |m, (a, b)| m.max((a - b).abs())) / scale
}

// ---- the other solvers ---------------------------------------------------

fn upper_csc(h: &[Vec<f64>]) -> CscMatrix<f64> {
    let n = h.len();
    let upper: Vec<Vec<f64>> = (0..n).map(|i| (0..n).map(|j| if j >= i { h[i][j] } else { 0.0 }).collect()).collect();
    CscMatrix::from(upper.iter().map(|r| r.iter()))
}

/// Clarabel's data: equalities in a zero cone, `a·x ≤ u` and `−a·x ≤ −l`
/// in a non-negative cone.
struct ClarabelData {
    p: CscMatrix<f64>,
    a: CscMatrix<f64>,
    b: Vec<f64>,
    cones: [clarabel::solver::SupportedConeT<f64>; 2],
}

fn clarabel_data(d: &Dense) -> ClarabelData {
    let (mut eq, mut ineq) = (Vec::new(), Vec::new());
    for (row, l, u) in d.all_rows() {
        if l == u {
            eq.push((row, u));
        } else {
            if u.is_finite() {
                ineq.push((row.clone(), u));
            }
            if l.is_finite() {
                ineq.push((row.iter().map(|v| -v).collect(), -l));
            }
        }
    }
    let rows: Vec<Vec<f64>> = eq.iter().chain(&ineq).map(|r| r.0.clone()).collect();
    let b: Vec<f64> = eq.iter().chain(&ineq).map(|r| r.1).collect();
    let a = CscMatrix::from(rows.iter().map(|r| r.iter()));
    ClarabelData { p: upper_csc(&d.h), a, b, cones: [ZeroConeT(eq.len()), NonnegativeConeT(ineq.len())] }
}

/// A Clarabel solver for `d` with `settings` (verbosity off).
fn clarabel_solver(d: &Dense, settings: DefaultSettings<f64>) -> (DefaultSolver<f64>, ClarabelData) {
    let c = clarabel_data(d);
    let settings = DefaultSettings { verbose: false, ..settings };
    let s = DefaultSolver::new(&c.p, &d.f, &c.a, &c.b, &c.cones, settings).expect("clarabel");
    (s, c)
}

/// Settings that allow in-place data updates (`update_q`, `update_A`,
/// `update_b`): presolve off and structural zeros kept.
fn updatable() -> DefaultSettings<f64> {
    DefaultSettings { presolve_enable: false, input_sparse_dropzeros: false, ..DefaultSettings::default() }
}

/// Clarabel's gap and feasibility tolerances tightened from 1e-8 to 1e-12,
/// for a comparison nearer ergo's accuracy (its default solution is 1e-9
/// from the active-set one).
fn tight(settings: DefaultSettings<f64>) -> DefaultSettings<f64> {
    DefaultSettings { tol_gap_abs: 1e-12, tol_gap_rel: 1e-12, tol_feas: 1e-12, ..settings }
}

fn clarabel_result(s: &DefaultSolver<f64>) -> (Vec<f64>, usize, bool) {
    let ok = matches!(s.solution.status, clarabel::solver::SolverStatus::Solved);
    (s.solution.x.clone(), s.info.iterations as usize, ok)
}

/// Clarabel built and solved (its default settings).
fn clarabel_solve(d: &Dense) -> (Vec<f64>, usize, bool) {
    let (mut s, _) = clarabel_solver(d, DefaultSettings::default());
    s.solve();
    clarabel_result(&s)
}

fn osqp_problem(d: &Dense) -> osqp::Problem {
    let rows = d.all_rows();
    let a: Vec<Vec<f64>> = rows.iter().map(|r| r.0.clone()).collect();
    let clip = |v: f64| v.clamp(-1e30, 1e30);
    let l: Vec<f64> = rows.iter().map(|r| clip(r.1)).collect();
    let u: Vec<f64> = rows.iter().map(|r| clip(r.2)).collect();
    let h: Vec<Vec<f64>> = d.h.clone();
    let p = osqp::CscMatrix::from(&h).into_upper_tri();
    let am = osqp::CscMatrix::from(&a);
    let settings = osqp::Settings::default()
        .verbose(false)
        .eps_abs(1e-9)
        .eps_rel(1e-9)
        .max_iter(200_000)
        .polish(true);
    osqp::Problem::new(p, &d.f, am, &l, &u, &settings).expect("osqp")
}

fn osqp_result(status: osqp::Status<'_>) -> (Vec<f64>, usize, bool) {
    let iter = status.iter() as usize;
    match status.x() {
        Some(x) => (x.to_vec(), iter, matches!(status, osqp::Status::Solved(_))),
        None => (Vec::new(), iter, false),
    }
}

/// QuadProg++: `CEᵀx + ce0 = 0`, `CIᵀx + ci0 ≥ 0`.
fn quadprog_solve(d: &Dense) -> (Vec<f64>, bool) {
    use ndarray::{Array1, Array2};
    let (mut eq, mut ineq) = (Vec::new(), Vec::new());
    for (row, l, u) in d.all_rows() {
        if l == u {
            eq.push((row, -u));
        } else {
            if u.is_finite() {
                ineq.push((row.iter().map(|v| -v).collect::<Vec<_>>(), u));
            }
            if l.is_finite() {
                ineq.push((row, -l));
            }
        }
    }
    let n = d.n;
    let g = Array2::from_shape_fn((n, n), |(i, j)| d.h[i][j]);
    let g0 = Array1::from(d.f.clone());
    let mat = |rows: &[(Vec<f64>, f64)]| Array2::from_shape_fn((n, rows.len()), |(i, k)| rows[k].0[i]);
    let vec = |rows: &[(Vec<f64>, f64)]| Array1::from(rows.iter().map(|r| r.1).collect::<Vec<_>>());
    let ce = (!eq.is_empty()).then(|| quadprogpp::Constraints::new(mat(&eq), vec(&eq)));
    let ci = (!ineq.is_empty()).then(|| quadprogpp::Constraints::new(mat(&ineq), vec(&ineq)));
    match quadprogpp::solve(g, g0, ce, ci) {
        Ok((x, _)) => (x, true),
        Err(_) => (Vec::new(), false),
    }
}

// ---- the cases -----------------------------------------------------------

const N: usize = 20;
const M: usize = 40;
/// Standard deviation of the linear term's jitter in the warm case, chosen
/// so that the active set changes in 70–90 % of the steps.
const DRIFT: f64 = 0.1;

fn random_problems(count: usize, kappa: f64, seed: u64) -> Vec<(SMatrix<f64, N, N>, SVector<f64, N>, SMatrix<f64, M, N>, SVector<f64, M>, SVector<f64, N>)> {
    let mut rng = Rng(seed);
    (0..count)
        .map(|_| {
            let p = generate::<N, M>(&mut rng, kappa, N / 2);
            (p.h, p.f, p.a, p.bu, p.x)
        })
        .collect()
}

fn dense(p: &(SMatrix<f64, N, N>, SVector<f64, N>, SMatrix<f64, M, N>, SVector<f64, M>, SVector<f64, N>)) -> Dense {
    Dense {
        n: N,
        h: (0..N).map(|i| (0..N).map(|j| p.0[(i, j)]).collect()).collect(),
        f: p.1.iter().copied().collect(),
        xl: vec![f64::NEG_INFINITY; N],
        xu: vec![f64::INFINITY; N],
        a: (0..M).map(|i| (0..N).map(|j| p.2[(i, j)]).collect()).collect(),
        bl: vec![f64::NEG_INFINITY; M],
        bu: p.3.iter().copied().collect(),
    }
}

/// Cold solves of `problems` by every solver; ergo on a preallocated workspace.
fn cold<T: ergo_core::Real>(case: &str, problems: &[(SMatrix<f64, N, N>, SVector<f64, N>, SMatrix<f64, M, N>, SVector<f64, M>, SVector<f64, N>)], others: bool) -> Vec<Row> {
    let inf = SVector::<T, N>::repeat(T::one() / T::zero());
    let bl = SVector::<T, M>::repeat(-(T::one() / T::zero()));
    let cast_m = |m: &SMatrix<f64, N, N>| m.map(ergo_core::real::<T>);
    let first = &problems[0];
    let mut ws = Box::new(QpSolver::<T, N, M>::new(&cast_m(&first.0), &first.1.map(ergo_core::real), &-inf, &inf, &first.2.map(ergo_core::real), &bl, &first.3.map(ergo_core::real), Settings::default()).expect("ergo"));
    let name = if T::default_epsilon() < ergo_core::real(1e-10) { "ergo f64" } else { "ergo f32" };
    let mut ergo = Row { case: case.into(), solver: name, times: vec![], iterations: vec![], error: 0.0, failures: 0, within: 0 };
    for p in problems {
        let (h, f, a, b) = (cast_m(&p.0), p.1.map(ergo_core::real), p.2.map(ergo_core::real), p.3.map(ergo_core::real));
        let t = Instant::now();
        ws.reset();
        let ok = ws.update_matrices(&h, &a).is_ok() && ws.update_linear(&f, &-inf, &inf, &bl, &b).is_ok() && ws.solve() == Status::Solved;
        ergo.times.push(t.elapsed().as_secs_f64() * 1e6);
        ergo.iterations.push(ws.info().iterations);
        if ok {
            let x: Vec<f64> = ws.solution().iter().map(|v| nalgebra::try_convert::<T, f64>(*v).unwrap_or(f64::NAN)).collect();
            let e = rel_error(&x, p.4.as_slice());
            ergo.error = ergo.error.max(e);
            ergo.within += usize::from(e <= 1e-6);
        } else {
            ergo.failures += 1;
        }
    }
    let mut rows = vec![ergo];
    if others {
        rows.extend(others_cold(case, problems.iter().map(|p| (dense(p), p.4.as_slice().to_vec()))));
    }
    rows
}

fn others_cold(case: &str, problems: impl Iterator<Item = (Dense, Vec<f64>)> + Clone) -> Vec<Row> {
    let mut out = Vec::new();
    let mut run = |solver: &'static str, f: &dyn Fn(&Dense) -> (Vec<f64>, usize, bool)| {
        let mut r = Row { case: case.into(), solver, times: vec![], iterations: vec![], error: 0.0, failures: 0, within: 0 };
        for (d, reference) in problems.clone() {
            let t = Instant::now();
            let (x, it, ok) = f(&d);
            r.times.push(t.elapsed().as_secs_f64() * 1e6);
            r.iterations.push(it);
            if ok {
                let e = rel_error(&x, &reference);
                r.error = r.error.max(e);
                r.within += usize::from(e <= 1e-6);
            } else {
                r.failures += 1;
            }
        }
        out.push(r);
    };
    run("Clarabel", &clarabel_solve);
    run("OSQP", &|d| osqp_result(osqp_problem(d).solve()));
    run("QuadProg++", &|d| {
        let (x, ok) = quadprog_solve(d);
        (x, 0, ok)
    });
    out
}

/// Warm re-solves where f drifts; returns the rows and the fraction of
/// steps whose working set changed.
fn warm(steps: usize) -> (Vec<Row>, f64, Vec<Vec<f64>>, Dense) {
    let mut rng = Rng(77);
    let p = generate::<N, M>(&mut rng, 1e3, N / 2);
    let inf = SVector::<f64, N>::repeat(f64::INFINITY);
    let bl = SVector::<f64, M>::repeat(f64::NEG_INFINITY);
    // f drifts around its nominal value: each step is f0 plus fresh noise,
    // as a measured load jitters around its mean.
    let fs: Vec<SVector<f64, N>> = (0..steps)
        .map(|_| p.f + SVector::<f64, N>::from_fn(|_, _| DRIFT * rng.normal()))
        .collect();
    let mut ws = Box::new(QpSolver::new(&p.h, &p.f, &-inf, &inf, &p.a, &bl, &p.bu, Settings::default()).expect("ergo"));
    let _ = ws.solve();
    let mut ergo = Row { case: "warm f drift".into(), solver: "ergo f64", times: vec![], iterations: vec![], error: 0.0, failures: 0, within: 0 };
    let set = |ws: &QpSolver<f64, N, M>| {
        let mut s: Vec<String> = ws.multipliers().map(|m| format!("{:?}", m.0)).collect();
        s.sort();
        s
    };
    let mut last = set(&ws);
    let mut changed = 0;
    let mut solutions = Vec::new();
    for f in &fs {
        let t = Instant::now();
        let ok = ws.update_linear(f, &-inf, &inf, &bl, &p.bu).is_ok() && ws.solve() == Status::Solved;
        ergo.times.push(t.elapsed().as_secs_f64() * 1e6);
        ergo.iterations.push(ws.info().iterations);
        if !ok {
            ergo.failures += 1;
        }
        let now = set(&ws);
        changed += usize::from(now != last);
        last = now;
        solutions.push(ws.solution().iter().copied().collect::<Vec<_>>());
    }
    let base = dense(&(p.h, p.f, p.a, p.bu, p.x));
    let mut rows = vec![ergo];
    // OSQP: update the linear term, warm start from its previous iterate.
    let mut o = osqp_problem(&base);
    let mut r = Row { case: "warm f drift".into(), solver: "OSQP (warm)", times: vec![], iterations: vec![], error: 0.0, failures: 0, within: 0 };
    for (f, x_ref) in fs.iter().zip(&solutions) {
        let t = Instant::now();
        o.update_lin_cost(f.as_slice());
        let (x, it, ok) = osqp_result(o.solve());
        r.times.push(t.elapsed().as_secs_f64() * 1e6);
        r.iterations.push(it);
        if ok { r.error = r.error.max(rel_error(&x, x_ref)); } else { r.failures += 1; }
    }
    rows.push(r);
    // Clarabel: `update_q` on one solver, then a solve (an interior-point
    // method has no warm start).
    let mut r = Row { case: "warm f drift".into(), solver: "Clarabel (update_q in place)", times: vec![], iterations: vec![], error: 0.0, failures: 0, within: 0 };
    let (mut s, _) = clarabel_solver(&base, updatable());
    for (f, x_ref) in fs.iter().zip(&solutions) {
        let q: Vec<f64> = f.iter().copied().collect();
        let t = Instant::now();
        let updated = s.update_q(&q).is_ok();
        s.solve();
        r.times.push(t.elapsed().as_secs_f64() * 1e6);
        let (x, it, ok) = clarabel_result(&s);
        r.iterations.push(it);
        if ok && updated { r.error = r.error.max(rel_error(&x, x_ref)); } else { r.failures += 1; }
    }
    rows.push(r);
    let mut r = Row { case: "warm f drift".into(), solver: "QuadProg++ (cold)", times: vec![], iterations: vec![], error: 0.0, failures: 0, within: 0 };
    for (f, x_ref) in fs.iter().zip(&solutions) {
        let d = Dense { f: f.iter().copied().collect(), ..base.clone() };
        let t = Instant::now();
        let (x, ok) = quadprog_solve(&d);
        r.times.push(t.elapsed().as_secs_f64() * 1e6);
        r.iterations.push(0);
        if ok { r.error = r.error.max(rel_error(&x, x_ref)); } else { r.failures += 1; }
    }
    rows.push(r);
    let fs_json: Vec<Vec<f64>> = fs.iter().map(|f| f.iter().copied().collect()).collect();
    (rows, changed as f64 / steps as f64, fs_json, base)
}

fn box_contacts() -> ([Contact<f64>; 8], Isometry3<f64>) {
    let s = 0.15;
    let c = |p: [f64; 3], n: [f64; 3], robot: bool| {
        if robot { Contact::robot(Vector3::from(p), Vector3::from(n)) } else { Contact::human(Vector3::from(p), Vector3::from(n)) }
    };
    let contacts = [
        c([0.0, s, 0.05], [0.0, -1.0, 0.0], false),
        c([0.0, -s, 0.05], [0.0, 1.0, 0.0], false),
        c([s, 0.0, -0.05], [-1.0, 0.0, 0.0], true),
        c([-s, 0.0, -0.05], [1.0, 0.0, 0.0], true),
        c([0.1, s, -0.1], [0.0, -1.0, 0.0], false),
        c([-0.1, -s, -0.1], [0.0, 1.0, 0.0], false),
        c([s, 0.1, 0.1], [-1.0, 0.0, 0.0], true),
        c([-s, -0.1, 0.1], [1.0, 0.0, 0.0], true),
    ];
    let pose = Isometry3::from_parts(Translation3::new(0.6, 0.1, 1.0), UnitQuaternion::from_euler_angles(0.1, -0.05, 0.3));
    (contacts, pose)
}

/// One timed solve: its time (µs), its iterations, and its solution to
/// compare with the reference (`Ok(None)`: solved, not compared; `Err`:
/// failed).
type Outcome = (f64, usize, Result<Option<Vec<f64>>, ()>);
type Step<'a> = (&'static str, Box<dyn FnMut() -> Outcome + 'a>);

/// Solves per solver in each turn of [`interleaved`].
const BLOCK: usize = 50;

/// Times `steps` in turns of [`BLOCK`] solves each, round-robin until each
/// has `repeats`, so that the shared machine's slow periods fall on every
/// solver alike and the ratios within a run hold (timed one solver after
/// another, a slow period can fall on one of them only). Within a turn a
/// solver keeps its data in cache, as a controller solving every cycle
/// does.
fn interleaved(case: &str, mut steps: Vec<Step<'_>>, reference: &[f64], repeats: usize) -> Vec<Row> {
    let mut rows: Vec<Row> = steps
        .iter()
        .map(|(solver, _)| Row { case: case.into(), solver, times: vec![], iterations: vec![], error: 0.0, failures: 0, within: 0 })
        .collect();
    for _ in 0..repeats.div_ceil(BLOCK) {
        for ((_, step), row) in steps.iter_mut().zip(&mut rows) {
            for _ in 0..BLOCK {
                    let (t, iterations, outcome) = step();
                row.times.push(t);
                row.iterations.push(iterations);
                match outcome {
                    Ok(Some(x)) => row.error = row.error.max(rel_error(&x, reference)),
                    Ok(None) => {}
                    Err(()) => row.failures += 1,
                }
            }
        }
    }
    rows
}

fn micros(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e6
}

fn hand_load(repeats: usize) -> (Vec<Row>, Vec<Dense>) {
    let (contacts, pose) = box_contacts();
    let four: [Contact<f64>; 4] = core::array::from_fn(|i| contacts[i]);
    let (mut rows, d4) = hand_load_case::<4, 12, 22>("hand load, 4 contacts", &pose, &four, repeats);
    let (rows8, d8) = hand_load_case::<8, 24, 38>("hand load, 8 contacts", &pose, &contacts, repeats);
    rows.extend(rows8);
    (rows, vec![d4, d8])
}

/// Every solver on the hand-load problem of a 10 kg box held at
/// `contacts`, interleaved; the reference is ergo's solution.
fn hand_load_case<const K: usize, const N: usize, const M: usize>(
    case: &str,
    pose: &Isometry3<f64>,
    contacts: &[Contact<f64>; K],
    repeats: usize,
) -> (Vec<Row>, Dense) {
    let build = |mass: f64| HandLoad::<f64, K, N, M>::new(pose, &Vector3::zeros(), mass, 9.81, contacts).expect("problem");
    let mut first = build(10.0);
    first.solve().forces.expect("balanced");
    let d = Dense::from_ergo(first.solver());
    let reference: Vec<f64> = first.solver().solution().iter().copied().collect();
    let solution = |x: &SVector<f64, N>| x.iter().copied().collect::<Vec<_>>();
    let steps: Vec<Step<'_>> = vec![
        ("ergo f64 HandLoad (built each time: new, solve)", Box::new(move || {
            let t = Instant::now();
            let mut p = build(10.0);
            let ok = p.solve().status == Status::Solved;
            let time = micros(t);
            (time, p.solver().info().iterations, if ok { Ok(Some(solution(p.solver().solution()))) } else { Err(()) })
        })),
        ("ergo f64 HandLoad (cold in place: reset, update, solve)", hand_load_in_place(build(12.0), pose, contacts, false)),
        ("ergo f64 HandLoad (update in place, warm; 10/12 kg)", hand_load_in_place(build(12.0), pose, contacts, true)),
        ("ergo f64 QpSolver (data set in place: reset, update_row_values, update_linear, solve)", qp_in_place::<N, M>(&d)),
        ("Clarabel (update_A, update_b in place)", clarabel_in_place(&d, updatable())),
        ("Clarabel (in place, tolerances 1e-12)", clarabel_in_place(&d, tight(updatable()))),
        ("Clarabel (built each time)", Box::new(|| {
            let t = Instant::now();
            let (x, it, ok) = clarabel_solve(&d);
            (micros(t), it, if ok { Ok(Some(x)) } else { Err(()) })
        })),
        ("OSQP (built each time)", Box::new(|| {
            let t = Instant::now();
            let (x, it, ok) = osqp_result(osqp_problem(&d).solve());
            (micros(t), it, if ok { Ok(Some(x)) } else { Err(()) })
        })),
        ("QuadProg++ (built each time)", Box::new(|| {
            let t = Instant::now();
            let (x, ok) = quadprog_solve(&d);
            (micros(t), 0, if ok { Ok(Some(x)) } else { Err(()) })
        })),
    ];
    let rows = interleaved(case, steps, &reference, repeats);
    (rows, d.clone())
}

/// The hand-load problem rebuilt in place (`HandLoad::update`) in one
/// preallocated workspace. Cold: the working set dropped before every
/// solve (`reset`), the 10 kg box each time. Warm: the box's mass
/// alternating 10 kg / 12 kg so that every solve has new data, warm from
/// the previous contact state; the 10 kg solves are compared.
fn hand_load_in_place<'a, const K: usize, const N: usize, const M: usize>(
    problem: HandLoad<f64, K, N, M>,
    pose: &'a Isometry3<f64>,
    contacts: &'a [Contact<f64>; K],
    warm: bool,
) -> Box<dyn FnMut() -> Outcome + 'a> {
    let mut p = Box::new(problem);
    let _ = p.solve();
    let mut round = 0usize;
    Box::new(move || {
        round += 1;
        let mass = if warm && round % 2 == 0 { 12.0 } else { 10.0 };
        let t = Instant::now();
        if !warm {
            p.reset();
        }
        let ok = p.update(pose, &Vector3::zeros(), mass, 9.81, contacts).is_ok() && p.solve().status == Status::Solved;
        let time = micros(t);
        let x = (mass == 10.0).then(|| p.solver().solution().iter().copied().collect());
        (time, p.solver().info().iterations, if ok { Ok(x) } else { Err(()) })
    })
}

/// ergo's solver on the problem's data as Clarabel gets it in place: one
/// preallocated workspace; each solve drops the working set (`reset`),
/// sets the values of `A`'s non-zeros on its pattern (`update_row_values`,
/// as Clarabel's `update_A` takes them for a fixed pattern), sets the
/// linear term and bounds (`update_linear`) and solves cold. Unlike the
/// `HandLoad` rows, no contact geometry is computed.
fn qp_in_place<'a, const N: usize, const M: usize>(d: &Dense) -> Box<dyn FnMut() -> Outcome + 'a> {
    let h = SMatrix::<f64, N, N>::from_fn(|i, j| d.h[i][j]);
    let a = SMatrix::<f64, M, N>::from_fn(|i, j| d.a[i][j]);
    let vector = |v: &[f64]| SVector::<f64, N>::from_column_slice(v);
    let rows = |v: &[f64]| SVector::<f64, M>::from_column_slice(v);
    let (f, xl, xu, bl, bu) = (vector(&d.f), vector(&d.xl), vector(&d.xu), rows(&d.bl), rows(&d.bu));
    let mut ws = Box::new(QpSolver::new(&h, &f, &xl, &xu, &a, &bl, &bu, Settings::default()).expect("ergo"));
    Box::new(move || {
        let t = Instant::now();
        ws.reset();
        let ok = ws.update_row_values(|i, j| a[(i, j)]).is_ok() && ws.update_linear(&f, &xl, &xu, &bl, &bu).is_ok() && ws.solve() == Status::Solved;
        let time = micros(t);
        (time, ws.info().iterations, if ok { Ok(Some(ws.solution().iter().copied().collect())) } else { Err(()) })
    })
}

/// Clarabel on one solver, its data set in place before every solve
/// (`update_A`, `update_b`; the same box each time), as ergo's cold in
/// place: the comparison for a controller that keeps its solver.
fn clarabel_in_place<'a>(d: &Dense, settings: DefaultSettings<f64>) -> Box<dyn FnMut() -> Outcome + 'a> {
    let (mut s, c) = clarabel_solver(d, settings);
    Box::new(move || {
        let t = Instant::now();
        let updated = s.update_A(&c.a).is_ok() && s.update_b(&c.b).is_ok();
        s.solve();
        let time = micros(t);
        let (x, it, ok) = clarabel_result(&s);
        (time, it, if ok && updated { Ok(Some(x)) } else { Err(()) })
    })
}

fn problem_json(d: &Dense) -> serde_json::Value {
    let fin = |v: &[f64]| v.iter().map(|x| x.clamp(-1e30, 1e30)).collect::<Vec<_>>();
    json!({"h": d.h, "f": d.f, "xl": fin(&d.xl), "xu": fin(&d.xu), "a": d.a, "bl": fin(&d.bl), "bu": fin(&d.bu)})
}

fn main() {
    let repeats = 1000;
    let cold_set = random_problems(repeats, 1e3, 4242);
    // Warm up caches and clocks before anything is timed.
    let _ = cold::<f64>("warm-up", &cold_set[..200], false);
    let mut rows = cold::<f64>("cold n = 20, m = 40", &cold_set, true);
    rows.extend(cold::<f32>("cold n = 20, m = 40", &cold_set, false));
    let (warm_rows, changed, fs, base) = warm(repeats);
    rows.extend(warm_rows);
    let (hand_rows, hand_problems) = hand_load(repeats);
    rows.extend(hand_rows);
    println!("Active set changed in {:.0} % of the warm steps.\n", changed * 100.0);
    print(&rows);
    let mut sweep = Vec::new();
    let mut sweep_json = Vec::new();
    for e in 1..=11 {
        let set = random_problems(50, 10f64.powi(e), 9000 + e as u64);
        let case = format!("κ = 1e{e}");
        sweep.extend(cold::<f64>(&case, &set, true));
        sweep_json.push(json!({"kappa": 10f64.powi(e), "problems": set.iter().map(|p| { let mut v = problem_json(&dense(p)); v["x"] = json!(p.4.as_slice()); v }).collect::<Vec<_>>()}));
    }
    println!("\nConditioning sweep (50 problems each; success = relative error ≤ 1e-6):\n");
    println!("| κ | solver | solved within 1e-6 | median µs |");
    println!("|---|---|---:|---:|");
    for r in &sweep {
        let (m, _, _) = stats(r.times.clone());
        println!("| {} | {} | {} | {m:.1} |", r.case, r.solver, r.within);
    }
    let out = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("out");
    std::fs::create_dir_all(&out).expect("out dir");
    let problems = json!({
        "cold": cold_set.iter().map(|p| { let mut v = problem_json(&dense(p)); v["x"] = json!(p.4.as_slice()); v }).collect::<Vec<_>>(),
        "warm": {"base": problem_json(&base), "f": fs},
        "hand_load": hand_problems.iter().map(problem_json).collect::<Vec<_>>(),
        "sweep": sweep_json,
    });
    std::fs::write(out.join("problems.json"), problems.to_string()).expect("write");
}
