"""Converts Maros–Meszaros problems from qpbenchmark's `.mat` files
(https://github.com/qpsolvers/maros_meszaros_qpbenchmark, `data/*.mat`) to
the JSON of `tests/data/qp/maros-meszaros-small/` (dense `P`, `A` whose last
`n` rows are the identity, `null` for an infinite bound), with `f_star`
from Clarabel (an independent interior-point solver), objective `+ r`.

usage: python3 tests/refgen/maros_convert.py OUT_DIR FILE.mat ...
needs: pip install scipy clarabel
"""
import json
import pathlib
import sys

import clarabel
import numpy as np
import scipy.io as sio
import scipy.sparse as sp

INF = 1e20  # the .mat files' infinity


def bound(v):
    return None if abs(v) >= INF else float(v)


def f_star(P, q, r, A, l, u):
    """min ½xᵀPx + qᵀx s.t. l ≤ Ax ≤ u, by Clarabel: equalities as a zero
    cone, the finite sides of the other rows as a nonnegative cone."""
    rows, b, eq = [], [], []
    for i in range(A.shape[0]):
        if l[i] == u[i]:
            eq.append(i)
    ineq_a, ineq_b = [], []
    for i in range(A.shape[0]):
        if l[i] == u[i]:
            continue
        if u[i] < INF:
            ineq_a.append(A[i]); ineq_b.append(u[i])
        if l[i] > -INF:
            ineq_a.append(-A[i]); ineq_b.append(-l[i])
    blocks, rhs, cones = [], [], []
    if eq:
        blocks.append(A[eq]); rhs.extend(u[eq]); cones.append(clarabel.ZeroConeT(len(eq)))
    if ineq_a:
        blocks.append(sp.vstack(ineq_a)); rhs.extend(ineq_b); cones.append(clarabel.NonnegativeConeT(len(ineq_a)))
    G = sp.csc_matrix(sp.vstack(blocks))
    s = clarabel.DefaultSettings()
    s.verbose = False
    s.tol_gap_abs = s.tol_gap_rel = s.tol_feas = 1e-10
    sol = clarabel.DefaultSolver(sp.csc_matrix(sp.triu(P)), q, G, np.array(rhs), cones, s).solve()
    assert str(sol.status) == "Solved", sol.status
    return float(sol.obj_val) + r


def convert(path, out):
    m = sio.loadmat(path)
    P = sp.csr_matrix(m["P"]); A = sp.csr_matrix(m["A"])
    q = m["q"].ravel().astype(float); r = float(m["r"].ravel()[0])
    l = m["l"].ravel().astype(float); u = m["u"].ravel().astype(float)
    n = P.shape[0]
    problem = {
        "n": n,
        "P": P.toarray().tolist(),
        "q": q.tolist(),
        "r": r,
        "A": A.toarray().tolist(),
        "l": [bound(v) for v in l],
        "u": [bound(v) for v in u],
        "f_star": f_star(P, q, r, A, l, u),
    }
    name = pathlib.Path(path).stem
    (pathlib.Path(out) / f"{name}.json").write_text(json.dumps(problem))
    print(name, n, A.shape[0] - n, problem["f_star"])


if __name__ == "__main__":
    for f in sys.argv[2:]:
        convert(f, sys.argv[1])
