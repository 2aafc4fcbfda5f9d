#!/usr/bin/env python3
"""Reference target postures for the simulated worker (hal-sim/src/worker.rs).

For hand targets in front of the reference subject (75 kg, 1.80 m male,
tests/data/models/whole_body.json), standing with the right foot at its
neutral pose (heel on the ground) and both legs flexed alike, the posture
that minimises the weighted joint displacement from the worker's habitual
posture subject to the right grip being at the target, within the worker's
joint ranges:

    min (u - u_h)^T W (u - u_h)   s.t.   grip(u) = x_t,  lower <= u <= upper

over the ten coordinates u (common hip, knee, ankle flexion of both legs,
the lumbar joint, the right shoulder and elbow). W per coordinate is the
mass the coordinate moves with the feet planted over the body mass: the
body above the feet for the leg coordinates, the subtree of the lumbar
joint, of the shoulder and of the elbow otherwise (the worker's documented
effort weights), computed here from the model file's masses.

Forward kinematics from Pinocchio (the tree built by pinocchio_ref.build,
the right-foot anchoring of posture_whole_body_ref.WholeBody.standing);
solved with scipy's SLSQP from the habitual posture. The habitual posture
and the joint ranges are the worker's data (worker.rs `habitual`, `RANGE`),
restated here.

Usage: pip install pin numpy scipy; python3 tests/refgen/worker_ref.py
Writes tests/data/worker/reference.json.
"""

import json
import pathlib

import numpy as np
import pinocchio as pin
from scipy.optimize import minimize

from posture_whole_body_ref import LEFT_ARM, LEFT_LEG, LUMBAR, RIGHT_ARM, RIGHT_LEG, WholeBody

ROOT = pathlib.Path(__file__).resolve().parents[1]
SEED = 20261212
CASES = 10

LEG_RANGE = [(-30, 120), (-45, 30), (-45, 35), (0, 140), (-50, 30), (-20, 35)]
LUMBAR_RANGE = [(-25, 80), (-35, 35), (-45, 45)]
ARM_RANGE = [(-60, 180), (-30, 180), (-90, 70), (0, 150)]
COORDS = [
    (RIGHT_LEG, LEFT_LEG),
    (RIGHT_LEG + 3, LEFT_LEG + 3),
    (RIGHT_LEG + 4, LEFT_LEG + 4),
    (LUMBAR,),
    (LUMBAR + 1,),
    (LUMBAR + 2,),
    (RIGHT_ARM,),
    (RIGHT_ARM + 1,),
    (RIGHT_ARM + 2,),
    (RIGHT_ARM + 3,),
]


def joint_range():
    r = [None] * 23
    for leg in (RIGHT_LEG, LEFT_LEG):
        r[leg : leg + 6] = LEG_RANGE
    r[LUMBAR : LUMBAR + 3] = LUMBAR_RANGE
    for arm in (RIGHT_ARM, LEFT_ARM):
        r[arm : arm + 4] = ARM_RANGE
    return np.radians(np.array(r, dtype=float))


def habitual():
    q = np.zeros(23)
    for leg in (RIGHT_LEG, LEFT_LEG):
        q[leg], q[leg + 3], q[leg + 4] = 0.1, 0.2, 0.1
    q[LUMBAR] = 0.1
    q[RIGHT_ARM], q[RIGHT_ARM + 1], q[RIGHT_ARM + 3] = 0.3, 0.1, np.pi / 2
    q[LEFT_ARM], q[LEFT_ARM + 1], q[LEFT_ARM + 3] = 0.1, 0.1, 0.3
    return q


def subtree_mass(m, i):
    children = [k for k, j in enumerate(m["joints"]) if j["parent"] == i]
    return m["joints"][i]["mass"] + sum(subtree_mass(m, k) for k in children)


def weights(m):
    total = m["base"]["mass"] + sum(j["mass"] for j in m["joints"])
    legs = subtree_mass(m, RIGHT_LEG) + subtree_mass(m, LEFT_LEG)
    moved = [total - legs] * 3 + [subtree_mass(m, c[0]) for c in COORDS[3:]]
    return np.array(moved) / total


def main():
    body = WholeBody()
    w = weights(body.m)
    rng_box = joint_range()
    q_h = habitual()
    u_h = np.array([q_h[c[0]] for c in COORDS])
    bounds = [tuple(rng_box[c[0]]) for c in COORDS]

    def posture(u):
        q = q_h.copy()
        for x, c in zip(u, COORDS):
            q[list(c)] = x
        return q

    def grip(u):
        body.standing(posture(u))
        return body.data.oMf[body.grip].translation.copy()

    rng = np.random.default_rng(SEED)
    cases = []
    while len(cases) < CASES:
        target = rng.uniform([0.3, -0.4, 0.5], [0.6, 0.0, 1.3])
        res = minimize(
            lambda u: (u - u_h) @ (w * (u - u_h)),
            u_h,
            jac=lambda u: 2 * w * (u - u_h),
            bounds=bounds,
            constraints=[{"type": "eq", "fun": lambda u: grip(u) - target}],
            method="SLSQP",
            options={"maxiter": 500, "ftol": 1e-12},
        )
        if not res.success or np.linalg.norm(grip(res.x) - target) > 1e-7:
            continue
        cases.append({"target": list(target), "u": list(res.x), "objective": float(res.fun), "q": list(posture(res.x))})
    out = ROOT / "data" / "worker"
    out.mkdir(parents=True, exist_ok=True)
    doc = {
        "generator": "tests/refgen/worker_ref.py",
        "pinocchio": pin.__version__,
        "numpy": np.__version__,
        "coordinates": [list(c) for c in COORDS],
        "weights": list(w),
        "habitual": list(q_h),
        "cases": cases,
    }
    (out / "reference.json").write_text(json.dumps(doc, indent=1) + "\n")


if __name__ == "__main__":
    main()
