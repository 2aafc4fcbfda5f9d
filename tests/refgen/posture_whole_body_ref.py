#!/usr/bin/env python3
"""Reference optima for ergo's posture optimiser on the 23-joint whole-body
model, standing on both feet (kim2021 eq. 9-15, 19 in 3D).

Built independently of ergo with Pinocchio (tests/data/models/whole_body.json,
pelvis-rooted free-flyer):

- the pelvis is placed so the right foot keeps its neutral standing pose
  (heel on the ground), and the left foot's pose is held by six equalities
  (position, and the rotation error log3(R_t^T R));
- overloading torques from RNEA: gravity minus the transposed Jacobians of
  the ground reactions and of the tool's weight at the right grip, with and
  without the tool (eq. 6-8); the double-support split is ergo's documented
  lever rule (ergo_core::observe::cop::GroundReaction::balancing), re-implemented here;
- CoP of the loaded body: combined CoM of body and 3.4 kg tool; the support
  polygon: convex hull of both soles' corners at the start, 2 cm margin;
- muscular manipulability (capacity_ref.muscular) of the right arm's four
  joints on the arm preset, normalised by its maximum over the sampled arm
  range (flexion and abduction 0-90 deg, rotation +-45 deg, elbow 0-120 deg)
  found here by a grid and L-BFGS-B, >= 80 %;
- weights |dGamma_k(q_start)| / Gamma_max,k(direction), ergo's whole-body table.

Start postures: legs straight (both feet flat), random lumbar and arm angles.
Each is solved with scipy's SLSQP and, when cyipopt is installed, IPOPT. Writes tests/data/posture/whole_body.json.

Usage: pip install pin numpy scipy [cyipopt: apt-get install coinor-libipopt-dev\nliblapack-dev libblas-dev libmumps-seq-dev]; python3 tests/refgen/posture_whole_body_ref.py
"""

import json
import os
import pathlib
import time

import numpy as np
import pinocchio as pin
from scipy.optimize import minimize

from capacity_ref import muscle_model, muscular
from pinocchio_ref import GRAVITY, build, configuration, joint_torques, load_model, to_ergo_columns

ROOT = pathlib.Path(__file__).resolve().parents[1]
SEED = 20261215
STARTS = int(os.environ.get("STARTS", "50"))
TOOL_MASS = 3.4
MARGIN = 0.02
THRESHOLD = 0.8
RIGHT_LEG, LEFT_LEG, LUMBAR, RIGHT_ARM, LEFT_ARM = 0, 6, 12, 15, 19


def bounds():
    lower = np.full(23, -0.5)
    upper = np.full(23, 0.5)
    for leg in (RIGHT_LEG, LEFT_LEG):
        lower[leg + 3] = 0.0
        upper[leg + 3] = 2.0
        upper[leg] = 1.5
    lower[RIGHT_ARM : RIGHT_ARM + 4] = [0.0, 0.0, -0.78, 0.17]
    upper[RIGHT_ARM : RIGHT_ARM + 4] = [1.57, 1.57, 0.78, 2.09]
    return lower, upper


def gamma_max():
    hip, knee, ankle, trunk, shoulder, abduction, elbow = (150, 200), (100, 200), (40, 150), (130, 200), (60, 70), 50, (60, 45)
    leg = [hip, (ankle[0],) * 2, (ankle[0],) * 2, knee, ankle, (ankle[0],) * 2]
    arm = [shoulder, (abduction,) * 2, (abduction,) * 2, elbow]
    trunk3 = [trunk, (trunk[0],) * 2, (trunk[0],) * 2]
    return np.array(leg + leg + trunk3 + arm + arm, dtype=float)


def hull(points):
    """Counter-clockwise convex hull (monotone chain) of 2D points."""
    pts = sorted(map(tuple, points))
    cross = lambda o, a, b: (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return [np.array(p) for p in lower[:-1] + upper[:-1]]


class WholeBody:
    def __init__(self):
        self.m = load_model("whole_body")
        self.model, self.e_map, self.l_map = build(self.m, -1)
        self.data = self.model.createData()
        self.mass = sum(i.mass for i in self.model.inertias)
        self.feet = {s: self.m["feet"][s] for s in ("left", "right")}
        self.grip = self.model.getFrameId("hand_right")
        self.hand_joint = self.l_map[self.m["hands"]["right"]["link"]]
        self.foot_joint = {s: self.l_map[f["link"]] for s, f in self.feet.items()}
        # Neutral standing: zero posture, heel on the ground.
        self.fk(np.zeros(3), np.array([0, 0, 0, 1.0]), np.zeros(23))
        lift = -self.data.oMf[self.model.getFrameId("heel_right")].translation[2]
        self.anchor = pin.SE3(self.data.oMi[self.foot_joint["right"]].rotation, self.data.oMi[self.foot_joint["right"]].translation + np.array([0, 0, lift]))
        arm = load_model("arm")
        self.arm, self.arm_map, _ = build(arm, -1)
        self.arm_data = self.arm.createData()
        self.arm_hand = self.arm.getFrameId("hand_right")
        self.muscles, self.fits = muscle_model()
        self.cache = {}

    def fk(self, pos, quat, q):
        cfg = configuration(self.model, self.e_map, pos, quat, q)
        pin.forwardKinematics(self.model, self.data, cfg)
        pin.updateFramePlacements(self.model, self.data)
        return cfg

    def standing(self, q):
        """The configuration with the right foot at its anchor."""
        self.fk(np.zeros(3), np.array([0, 0, 0, 1.0]), q)
        base = self.anchor * self.data.oMi[self.foot_joint["right"]].inverse()
        return self.fk(base.translation, pin.Quaternion(base.rotation).coeffs(), q)

    def reaction(self, cop, force):
        """ergo's lever-rule split: per foot, (joint id, point, force)."""
        centre = {}
        for s in ("left", "right"):
            heel = self.data.oMf[self.model.getFrameId(f"heel_{s}")].translation
            toe = self.data.oMf[self.model.getFrameId(f"toe_{s}")].translation
            mid = 0.5 * (heel + toe)
            centre[s] = np.array([mid[0], mid[1], 0.0])
        d = centre["right"] - centre["left"]
        t = float(np.clip((cop - centre["left"]) @ d / (d @ d), 0.0, 1.0))
        shares = {"left": 1.0 - t, "right": t}
        offset = cop - (shares["left"] * centre["left"] + shares["right"] * centre["right"])
        return [(self.foot_joint[s], centre[s] + offset, shares[s] * force) for s in ("left", "right")]

    def torques(self, cfg, com, tool):
        """Static joint torques with the ground reaction balancing body (+ tool)."""
        grip = self.data.oMf[self.grip].translation.copy()
        mass = self.mass + (TOOL_MASS if tool else 0.0)
        cop_xy = (self.mass * com + (TOOL_MASS * grip if tool else 0.0)) / mass
        cop = np.array([cop_xy[0], cop_xy[1], 0.0])
        fext = [pin.Force.Zero() for _ in range(self.model.njoints)]

        def add(jid, point, f):
            o = self.data.oMi[jid]
            fext[jid] = fext[jid] + pin.Force(o.rotation.T @ f, o.rotation.T @ np.cross(point - o.translation, f))

        for jid, point, f in self.reaction(cop, np.array([0.0, 0.0, mass * GRAVITY])):
            add(jid, point, f)
        if tool:
            add(self.hand_joint, grip, np.array([0.0, 0.0, -TOOL_MASS * GRAVITY]))
        zero = np.zeros(self.model.nv)
        tau = pin.rnea(self.model, self.data, cfg, zero, zero, fext)
        return np.array(joint_torques(self.model, self.e_map, tau)), cop_xy[:2]

    def evaluate(self, q):
        key = q.tobytes()
        if key in self.cache:
            return self.cache[key]
        cfg = self.standing(q)
        com = pin.centerOfMass(self.model, self.data, cfg)
        without, _ = self.torques(cfg, com, False)
        with_tool, cop = self.torques(cfg, com, True)
        left = self.data.oMi[self.foot_joint["left"]]
        out = {"delta": with_tool - without, "cop": cop, "left": (left.rotation.copy(), left.translation.copy()), "capacity": self.arm_ratio(q[RIGHT_ARM : RIGHT_ARM + 4])}
        self.cache[key] = out
        return out

    def arm_ratio(self, qa):
        cfg = configuration(self.arm, self.arm_map, np.zeros(3), np.array([0, 0, 0, 1.0]), qa)
        pin.computeJointJacobians(self.arm, self.arm_data, cfg)
        pin.updateFramePlacements(self.arm, self.arm_data)
        jac = pin.getFrameJacobian(self.arm, self.arm_data, self.arm_hand, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        j = to_ergo_columns(self.arm, self.arm_map, jac, np.eye(3))[:3, 6:]
        if np.linalg.svd(j, compute_uv=False)[-1] < 1e-6 * np.linalg.svd(j, compute_uv=False)[0]:
            return 0.0
        return muscular(j, qa, self.muscles, self.fits)["ratio"]

    def polygon(self, q):
        """Half-planes (n, b) of the hull of both soles at posture q."""
        self.standing(q)
        corners = []
        for s, f in self.feet.items():
            heel = self.data.oMf[self.model.getFrameId(f"heel_{s}")].translation[:2]
            toe = self.data.oMf[self.model.getFrameId(f"toe_{s}")].translation[:2]
            along = (toe - heel) / np.linalg.norm(toe - heel)
            lateral = np.array([-along[1], along[0]]) * f["half_width"]
            corners += [heel + lateral, heel - lateral, toe + lateral, toe - lateral]
        h = hull(corners)
        planes = []
        for a, b in zip(h, h[1:] + h[:1]):
            e = b - a
            n = np.array([e[1], -e[0]]) / np.linalg.norm(e)
            planes.append((n, float(n @ a)))
        return planes


def capacity_max(s):
    lo = np.radians([0.0, 0.0, -45.0, 0.0])
    hi = np.radians([90.0, 90.0, 45.0, 120.0])
    best = (-1.0, None)
    for a in np.linspace(lo[0], hi[0], 7):
        for b in np.linspace(lo[1], hi[1], 7):
            for c in np.linspace(lo[2], hi[2], 7):
                for d in np.linspace(lo[3], hi[3], 13):
                    r = s.arm_ratio(np.array([a, b, c, d]))
                    if r > best[0]:
                        best = (r, np.array([a, b, c, d]))
    res = minimize(lambda x: -s.arm_ratio(x), best[1], method="L-BFGS-B", bounds=list(zip(lo, hi)))
    return max(best[0], -res.fun)


def weights(delta, limits):
    return np.abs(delta / np.where(delta >= 0.0, limits[:, 0], limits[:, 1]))


def slsqp(s, q0, w, planes, left0, m_max, lower, upper):
    def objective(q):
        d = s.evaluate(q)["delta"]
        return 0.5 * float(np.sum(w * d * d))

    def inequalities(q):
        e = s.evaluate(q)
        g = [b - MARGIN - n @ e["cop"] for n, b in planes]
        g.append(e["capacity"] / m_max - THRESHOLD)
        return np.array(g)

    def equalities(q):
        r, p = s.evaluate(q)["left"]
        return np.concatenate([p - left0[1], pin.log3(left0[0].T @ r)])

    t = time.perf_counter()
    res = minimize(objective, q0, method="SLSQP", bounds=list(zip(lower, upper)), constraints=[{"type": "ineq", "fun": inequalities}, {"type": "eq", "fun": equalities}], options={"maxiter": 300, "ftol": 1e-12})
    elapsed = time.perf_counter() - t
    feasible = bool(np.all(inequalities(res.x) >= -1e-6) and np.all(np.abs(equalities(res.x)) <= 1e-6))
    return {"solver": "scipy SLSQP", "q": [float(x) for x in res.x], "objective": float(res.fun), "success": bool(res.success), "feasible": feasible, "iterations": int(res.nit), "seconds": elapsed}


def ipopt(s, q0, w, planes, left0, m_max, lower, upper):
    try:
        from cyipopt import minimize_ipopt
    except ImportError:
        return None

    def objective(q):
        d = s.evaluate(q)["delta"]
        return 0.5 * float(np.sum(w * d * d))

    def inequalities(q):
        e = s.evaluate(q)
        g = [b - MARGIN - n @ e["cop"] for n, b in planes]
        g.append(e["capacity"] / m_max - THRESHOLD)
        return np.array(g)

    def equalities(q):
        r, p = s.evaluate(q)["left"]
        return np.concatenate([p - left0[1], pin.log3(left0[0].T @ r)])

    t = time.perf_counter()
    res = minimize_ipopt(objective, q0, bounds=list(zip(lower, upper)), constraints=[{"type": "ineq", "fun": inequalities}, {"type": "eq", "fun": equalities}], options={"tol": 1e-9, "print_level": 0, "sb": "yes", "max_iter": 500})
    elapsed = time.perf_counter() - t
    feasible = bool(np.all(inequalities(res.x) >= -1e-6) and np.all(np.abs(equalities(res.x)) <= 1e-6))
    return {"solver": "IPOPT", "q": [float(x) for x in res.x], "objective": float(res.fun), "success": bool(res.success), "feasible": feasible, "iterations": int(res.nit), "seconds": elapsed}


def main():
    rng = np.random.default_rng(SEED)
    s = WholeBody()
    lower, upper = bounds()
    limits = gamma_max()
    m_max = capacity_max(s)
    cases = []
    for _ in range(STARTS):
        q0 = np.zeros(23)
        q0[LUMBAR : LUMBAR + 3] = rng.uniform(-0.3, 0.3, size=3)
        q0[RIGHT_ARM : RIGHT_ARM + 4] = rng.uniform(lower[RIGHT_ARM : RIGHT_ARM + 4], upper[RIGHT_ARM : RIGHT_ARM + 4])
        q0[LEFT_ARM : LEFT_ARM + 4] = rng.uniform(-0.5, 0.5, size=4)
        s.cache.clear()
        e = s.evaluate(q0)
        w = weights(e["delta"], limits)
        planes = s.polygon(q0)
        runs = [r for r in (slsqp(s, q0, w, planes, e["left"], m_max, lower, upper), ipopt(s, q0, w, planes, e["left"], m_max, lower, upper)) if r]
        cases.append({"start": [float(x) for x in q0], "start_torques": [float(x) for x in e["delta"]], "weights": [float(x) for x in w], "runs": runs})
        print(f"case {len(cases) - 1}: " + ", ".join(f"{r['solver']} {r['objective']:.6f} feasible={r['feasible']} {r['seconds']:.2f} s" for r in runs), flush=True)
    out = ROOT / "data" / "posture"
    out.mkdir(parents=True, exist_ok=True)
    doc = {"generator": "tests/refgen/posture_whole_body_ref.py", "pinocchio": pin.__version__, "numpy": np.__version__, "tool_mass": TOOL_MASS, "cop_margin": MARGIN, "threshold": THRESHOLD, "capacity_max": m_max, "lower": list(lower), "upper": list(upper), "cases": cases}
    (out / "whole_body.json").write_text(json.dumps(doc) + "\n")
    print(f"M_max {m_max:.6f}; {sum(any(r['feasible'] for r in c['runs']) for c in cases)}/{len(cases)} cases with a feasible reference")


if __name__ == "__main__":
    main()
