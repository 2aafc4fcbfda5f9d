//! The sparse row products (`Settings::sparse_rows`): with a diagonal `H`
//! and a sparse `A` the solver visits only `A`'s non-zeros; it must give
//! the dense products' answer, also after edits that keep the pattern, grow
//! it, or fill it.

use ergo_core::decide::qp::{QpSolver, Settings, Status};
use ergo_tests::qp::Problem;
use ergo_tests::random_qp::Rng;
use nalgebra::{SMatrix, SVector};

const N: usize = 18;
const M: usize = 30;

type Rows = SMatrix<f64, M, N>;
type Edit = Box<dyn Fn(&mut Rows)>;
type Sparse = Problem<N, M>;

/// A random problem with a diagonal `H`, about `density` of `A` non-zero
/// (every row at least one entry), box bounds on `x`, two-sided rows and
/// two equalities, feasible at a random interior point `x0`.
fn sparse_problem(rng: &mut Rng, density: f64) -> Sparse {
    let h = SMatrix::from_diagonal(&SVector::from_fn(|_, _| 0.5 + 4.0 * rng.uniform()));
    let mut a = SMatrix::<f64, M, N>::zeros();
    for i in 0..M {
        a[(i, (rng.uniform() * N as f64) as usize % N)] = rng.normal();
        for j in 0..N {
            if rng.uniform() < density {
                a[(i, j)] = rng.normal();
            }
        }
    }
    let x0 = SVector::<f64, N>::from_fn(|_, _| rng.normal() * 0.5);
    let ax0 = a * x0;
    let slack = |rng: &mut Rng| 0.05 + rng.uniform();
    let row_lower = SVector::from_fn(|i, _| if i < 2 { ax0[i] } else { ax0[i] - slack(rng) });
    let row_upper = SVector::from_fn(|i, _| if i < 2 { ax0[i] } else { ax0[i] + slack(rng) });
    Sparse {
        h,
        f: SVector::from_fn(|_, _| 3.0 * rng.normal()),
        lower: x0.map(|x| x - 1.0),
        upper: x0.map(|x| x + 1.0),
        a,
        row_lower,
        row_upper,
    }
}

fn solver(p: &Sparse, sparse_rows: bool) -> QpSolver<f64, N, M> {
    p.solver(Settings {
        sparse_rows,
        ..Settings::default()
    })
}

/// Solves both and checks that they agree (status; if solved, the KKT
/// conditions of `qp`, the solution and the working-set size). Returns
/// whether they solved.
fn agree(qp: &mut QpSolver<f64, N, M>, reference: &mut QpSolver<f64, N, M>, what: &str) -> bool {
    let status = qp.solve();
    assert_eq!(status, reference.solve(), "{what}: status");
    if status != Status::Solved {
        assert_eq!(status, Status::Infeasible, "{what}");
        return false;
    }
    let (h, f, lower, upper, a, row_lower, row_upper) = qp.problem();
    let (h, f, lower, upper, a) = (*h, *f, *lower, *upper, *a);
    let (row_lower, row_upper) = (*row_lower, *row_upper);
    ergo_tests::qp::assert_kkt(qp, &h, &f, &lower, &upper, &a, &row_lower, &row_upper, 1e-8);
    let (x, want) = (qp.solution(), reference.solution());
    let err = (x - want).amax() / (1.0 + want.amax());
    assert!(err <= 1e-9, "{what}: solutions differ by {err:e}");
    assert_eq!(
        qp.info().working_set,
        reference.info().working_set,
        "{what}: working set"
    );
    true
}

#[test]
fn sparse_products_give_the_dense_solution() {
    let mut rng = Rng(91);
    for trial in 0..200 {
        let p = sparse_problem(&mut rng, 0.12);
        let mut qp = solver(&p, true);
        let mut dense = solver(&p, false);
        assert!(qp.sparse_rows(), "trial {trial}: sparse rows not used");
        assert!(!dense.sparse_rows());
        assert!(agree(&mut qp, &mut dense, &format!("trial {trial}")));
    }
}

#[test]
fn dense_rows_or_hessian_keep_the_dense_products() {
    let mut rng = Rng(5);
    let p = sparse_problem(&mut rng, 0.6);
    assert!(!solver(&p, true).sparse_rows(), "A is 60 % full");
    let mut p = sparse_problem(&mut rng, 0.1);
    p.h[(0, 1)] = 0.1;
    p.h[(1, 0)] = 0.1;
    assert!(!solver(&p, true).sparse_rows(), "H is not diagonal");
}

#[test]
fn edits_that_keep_grow_or_fill_the_pattern_solve_as_a_new_solver() {
    let mut rng = Rng(17);
    let mut solved = 0;
    for trial in 0..60 {
        let p = sparse_problem(&mut rng, 0.12);
        let mut qp = solver(&p, true);
        assert_eq!(qp.solve(), Status::Solved);
        // Kept: the same non-zeros, new values (and one of them zeroed).
        let wobble: SMatrix<f64, M, N> = SMatrix::from_fn(|_, _| 1.0 + 0.01 * rng.normal());
        let (i0, j0) = (0..M * N)
            .map(|k| (k % M, k / M))
            .find(|&(i, j)| i >= 2 && p.a[(i, j)] != 0.0)
            .expect("a non-zero");
        // Grown: one new non-zero outside the pattern.
        let (i1, j1) = (0..M * N)
            .map(|k| (k % M, k / M))
            .find(|&(i, j)| i >= 2 && p.a[(i, j)] == 0.0)
            .expect("a zero");
        let grow = 0.3 * rng.normal();
        let edits: [(&str, Edit); 3] = [
            (
                "kept",
                Box::new(move |a: &mut Rows| {
                    a.component_mul_assign(&wobble);
                    a[(i0, j0)] = 0.0;
                }),
            ),
            ("grown", Box::new(move |a: &mut Rows| a[(i1, j1)] = grow)),
            (
                "filled",
                Box::new(|a: &mut Rows| {
                    for x in a.iter_mut().filter(|x| **x == 0.0) {
                        *x = 1e-3;
                    }
                }),
            ),
        ];
        for (what, edit) in &edits {
            qp.edit_rows(|a| edit(a)).expect("finite edit");
            let (_, _, _, _, a, _, _) = qp.problem();
            let edited = Sparse { a: *a, ..p };
            let mut fresh = solver(&edited, false);
            solved += usize::from(agree(
                &mut qp,
                &mut fresh,
                &format!("trial {trial}, {what}"),
            ));
            let again = solver(&edited, true);
            assert_eq!(
                qp.sparse_rows(),
                again.sparse_rows(),
                "trial {trial}, {what}: the edit decides as a new solver"
            );
        }
    }
    assert!(solved >= 150, "{solved} of 180 edited problems solved");
}

#[test]
fn a_non_finite_edit_on_or_off_the_pattern_is_refused_and_named() {
    use ergo_core::decide::qp::{QpData, QpError};
    let mut rng = Rng(3);
    let p = sparse_problem(&mut rng, 0.12);
    let mut qp = solver(&p, true);
    assert!(qp.sparse_rows());
    let on = (0..M * N)
        .map(|k| (k % M, k / M))
        .find(|&(i, j)| p.a[(i, j)] != 0.0)
        .expect("a non-zero");
    let off = (0..M * N)
        .map(|k| (k % M, k / M))
        .find(|&(i, j)| p.a[(i, j)] == 0.0)
        .expect("a zero");
    for ((i, j), bad) in [(on, f64::NAN), (off, f64::INFINITY), (off, f64::NAN)] {
        let edit = qp.edit_rows(|a| {
            *a = p.a;
            a[(i, j)] = bad;
        });
        assert_eq!(edit, Err(QpError::NotFinite(QpData::Rows(i, j))));
        assert_eq!(qp.solve(), Status::InvalidData);
    }
    qp.edit_rows(|a| *a = p.a).expect("finite rows");
    assert!(qp.sparse_rows());
    assert!(agree(&mut qp, &mut solver(&p, false), "after the refusals"));
}

#[test]
fn new_values_on_the_pattern_solve_as_a_new_solver() {
    use ergo_core::decide::qp::{QpData, QpError};
    let mut rng = Rng(29);
    for trial in 0..60 {
        let p = sparse_problem(&mut rng, 0.12);
        let mut qp = solver(&p, true);
        assert_eq!(qp.solve(), Status::Solved);
        let wobble: Rows = SMatrix::from_fn(|_, _| 1.0 + 0.01 * rng.normal());
        let a = p.a.component_mul(&wobble);
        let mut asked = 0;
        qp.update_row_values(|i, j| {
            asked += 1;
            a[(i, j)]
        })
        .expect("finite values");
        let nonzeros = p.a.iter().filter(|x| **x != 0.0).count();
        assert_eq!(asked, nonzeros, "trial {trial}: asked off the pattern");
        assert!(qp.sparse_rows());
        let moved = Sparse { a, ..p };
        assert_eq!(qp.problem().4, &a, "trial {trial}: A as given");
        agree(
            &mut qp,
            &mut solver(&moved, false),
            &format!("trial {trial}"),
        );
    }
    // A non-finite value is refused and named; the next values are asked
    // for every entry, and solve as given.
    let p = sparse_problem(&mut rng, 0.12);
    let mut qp = solver(&p, true);
    let (i0, j0) = (0..M * N)
        .map(|k| (k % M, k / M))
        .find(|&(i, j)| p.a[(i, j)] != 0.0)
        .expect("a non-zero");
    let refused = qp.update_row_values(|i, j| {
        if (i, j) == (i0, j0) {
            f64::NAN
        } else {
            p.a[(i, j)]
        }
    });
    assert_eq!(refused, Err(QpError::NotFinite(QpData::Rows(i0, j0))));
    assert_eq!(qp.solve(), Status::InvalidData);
    let mut asked = 0;
    qp.update_row_values(|i, j| {
        asked += 1;
        p.a[(i, j)]
    })
    .expect("finite values");
    assert_eq!(asked, M * N);
    assert!(agree(&mut qp, &mut solver(&p, false), "after the refusal"));
}

#[test]
fn new_values_with_dense_products_are_asked_for_every_entry() {
    let mut rng = Rng(41);
    let mut p = sparse_problem(&mut rng, 0.1);
    p.h[(0, 1)] = 0.1;
    p.h[(1, 0)] = 0.1;
    let mut qp = solver(&p, true);
    assert!(!qp.sparse_rows());
    let a: Rows = SMatrix::from_fn(|i, j| p.a[(i, j)] * (1.0 + 0.01 * ((i + j) as f64).sin()));
    let mut asked = 0;
    qp.update_row_values(|i, j| {
        asked += 1;
        a[(i, j)]
    })
    .expect("finite values");
    assert_eq!(asked, M * N);
    assert!(agree(
        &mut qp,
        &mut solver(&Sparse { a, ..p }, false),
        "dense"
    ));
}
