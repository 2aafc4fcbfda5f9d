#!/usr/bin/env python3
"""Reference solutions for ergo's QP solver from DAQP and quadprog.

- 20 random strictly convex QPs (n = 20, m = 40, condition number 1e3,
  10 active rows), min 1/2 x'Hx + f'x s.t. A x <= b.
- The hand-load QP of vanderspaa2020 eq. 1 (formulated as in
  ergo-core/src/decide/handload.rs: three force components per contact in the basis
  normal / t1 / t2 with the same tangent rule, the inscribed friction
  pyramid, Table II limits) for a 10 kg box held by 4 and by 8 contacts, and
  a grasp that cannot hold it (every hand on the top face).

Usage: pip install numpy daqp quadprog; python3 tests/refgen/qp_ref.py
"""

import json
import pathlib

import daqp
import numpy as np
import quadprog

ROOT = pathlib.Path(__file__).resolve().parents[1]
SEED = 20261214


def random_qp(rng, n=20, m=40, kappa=1e3, active=10):
    q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    h = q @ np.diag(kappa ** (np.arange(n) / (n - 1))) @ q.T
    h = (h + h.T) / 2
    x = rng.normal(size=n)
    a = rng.normal(size=(m, n))
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    b = a @ x + np.where(np.arange(m) < active, 0.0, rng.uniform(0.1, 1.0, size=m))
    lam = np.where(np.arange(m) < active, rng.uniform(0.1, 1.0, size=m), 0.0)
    f = -(h @ x + a.T @ lam)
    return h, f, a, b


def solve_daqp(h, f, a, bu, bl, sense=None):
    x, fval, flag, info = daqp.solve(h, f, a, bu, bl, sense)
    return np.array(x), flag


def solve_quadprog(h, f, a, bu, bl):
    # quadprog: min 1/2 x'Gx - a'x  s.t.  C'x >= b, first meq equalities.
    eq = np.isclose(bu, bl)
    rows_eq = a[eq]
    rows_up = a[~eq & np.isfinite(bu)]
    rows_lo = a[~eq & np.isfinite(bl)]
    c = np.vstack([rows_eq, -rows_up, rows_lo]).T
    b = np.concatenate([bu[eq], -bu[~eq & np.isfinite(bu)], bl[~eq & np.isfinite(bl)]])
    return quadprog.solve_qp(h, -f, c, b, meq=int(eq.sum()))[0]


def tangents(n):
    k = int(np.argmin(np.abs(n)))
    e = np.eye(3)[k]
    t1 = e - n * (n @ e)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def hand_load(pose_r, pose_t, com, mass, g, contacts):
    """The QP matrices: x = [F_N, F_T1, F_T2] per contact."""
    k = len(contacts)
    n_var, m_rows = 3 * k, 6 + 4 * k
    a = np.zeros((m_rows, n_var))
    lower = np.full(n_var, -np.inf)
    upper = np.full(n_var, np.inf)
    c = pose_r @ com + pose_t
    for i, ct in enumerate(contacts):
        n = pose_r @ (np.array(ct["normal"]) / np.linalg.norm(ct["normal"]))
        t1, t2 = tangents(n)
        p = pose_r @ np.array(ct["point"]) + pose_t
        for j, d in enumerate((n, t1, t2)):
            a[0:3, 3 * i + j] = d
            a[3:6, 3 * i + j] = np.cross(p - c, d)
        lower[3 * i] = -ct["max_pull"]
        upper[3 * i] = ct["max_push"]
        for kk in range(2):
            for jj, sign in enumerate((1.0, -1.0)):
                row = 6 + 4 * i + 2 * kk + jj
                a[row, 3 * i] = -ct["friction"]
                a[row, 3 * i + 1 + kk] = sign * np.sqrt(2.0)
    bl = np.concatenate([[0, 0, mass * g, 0, 0, 0], np.full(4 * k, -np.inf)])
    bu = np.concatenate([[0, 0, mass * g, 0, 0, 0], np.zeros(4 * k)])
    h = 2.0 * np.eye(n_var)
    return h, a, lower, upper, bl, bu


def contact(point, normal, robot):
    return {"point": point, "normal": normal, "max_push": 137.3 if robot else 98.1, "max_pull": 0.0, "friction": 1.1}


def euler(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


def hand_load_case(name, contacts, rpy):
    pose_r, pose_t = euler(*rpy), np.array([0.6, 0.1, 1.0])
    com, mass, g = np.array([0.0, 0.0, 0.0]), 10.0, 9.81
    h, a, lower, upper, bl, bu = hand_load(pose_r, pose_t, com, mass, g, contacts)
    # DAQP takes the simple bounds first.
    x_d, flag = solve_daqp(h, np.zeros(len(h)), a, np.concatenate([upper, bu]), np.concatenate([lower, bl]))
    case = {"name": name, "rpy": list(rpy), "translation": list(pose_t), "com": list(com), "mass": mass, "gravity": g, "contacts": contacts, "daqp_exitflag": int(flag)}
    if flag >= 1:
        box_rows = np.vstack([np.eye(len(h)), a])
        x_q = solve_quadprog(h, np.zeros(len(h)), box_rows, np.concatenate([upper, bu]), np.concatenate([lower, bl]))
        case.update({"daqp": list(map(float, x_d)), "quadprog": list(map(float, x_q)), "objective": float(x_d @ x_d)})
    return case


def main():
    rng = np.random.default_rng(SEED)
    problems = []
    for _ in range(20):
        h, f, a, b = random_qp(rng)
        x_d, flag = solve_daqp(h, f, a, b, np.full(len(b), -1e30))
        assert flag >= 1
        x_q = solve_quadprog(h, f, a, b, np.full(len(b), -np.inf))
        problems.append({"h": h.tolist(), "f": f.tolist(), "a": a.tolist(), "b": b.tolist(), "daqp": x_d.tolist(), "quadprog": x_q.tolist()})
    s = 0.15  # half the box's side (m)
    four = [contact([0.0, s, 0.05], [0, -1, 0], False), contact([0.0, -s, 0.05], [0, 1, 0], False), contact([s, 0.0, -0.05], [-1, 0, 0], True), contact([-s, 0.0, -0.05], [1, 0, 0], True)]
    eight = four + [contact([0.1, s, -0.1], [0, -1, 0], False), contact([-0.1, -s, -0.1], [0, 1, 0], False), contact([s, 0.1, 0.1], [-1, 0, 0], True), contact([-s, -0.1, 0.1], [1, 0, 0], True)]
    top = [contact([x, y, s], [0, 0, -1], i >= 2) for i, (x, y) in enumerate([(0.1, 0.1), (-0.1, 0.1), (0.1, -0.1), (-0.1, -0.1)])]
    cases = [
        hand_load_case("four", four, (0.1, -0.05, 0.3)),
        hand_load_case("eight", eight, (-0.2, 0.1, 1.0)),
        hand_load_case("top_only", top, (0.0, 0.0, 0.0)),
    ]
    out = ROOT / "data" / "qp" / "reference.json"
    out.write_text(json.dumps({"generator": "tests/refgen/qp_ref.py", "daqp": "python package daqp", "random": problems, "hand_load": cases}) + "\n")
    print({c["name"]: c.get("objective", "infeasible") for c in cases}, [c["daqp_exitflag"] for c in cases])


if __name__ == "__main__":
    main()
