#!/usr/bin/env python3
"""Reference optima for ergo's posture optimiser (kim2021 eq. 9-15, 19).

The same problem as `ergo_core::decide::optimal_posture`, built independently:

- kinematics and joint torques from Pinocchio on the five-joint sagittal
  preset (tests/data/models/sagittal.json) re-rooted at the supporting foot
  (so the foot stays where it is and the pelvis follows the legs), with the
  overloading torques "the physical way": RNEA with the tool's weight at
  the grip minus RNEA without it (kim2021 eq. 6-8 in single support);
- the CoP of the loaded body: the horizontal position of the combined CoM
  of body (Pinocchio) and tool (eq. 1, 4, quasi-static);
- the support polygon: the foot's sole rectangle (heel to toe, half-width
  either side), fixed since the foot does not move; the CoP keeps a margin
  from every edge (eq. 14);
- the part (grip point) inside a world box (eq. 15);
- the muscular manipulability capacity of the right arm (eq. 16-19) with
  numpy (capacity_ref.muscular on the arm preset's Jacobian from
  Pinocchio), normalised by its maximum over the sagittal arm's workspace,
  found here by a grid and a bounded refinement;
- weights w_k = |dGamma_k(q_start)| / Gamma_max,k(direction) (eq. 9).

Each start posture is solved with scipy's SLSQP (and cyipopt's IPOPT when it
is installed). Writes tests/data/posture/sagittal.json.

Usage: pip install pin numpy scipy [cyipopt: apt-get install coinor-libipopt-dev\nliblapack-dev libblas-dev libmumps-seq-dev]; python3 tests/refgen/posture_ref.py
"""

import json
import pathlib
import time

import numpy as np
import pinocchio as pin
from scipy.optimize import minimize

from capacity_ref import muscle_model, muscular
from pinocchio_ref import GRAVITY, build, configuration, joint_torques, load_model, to_ergo_columns

ROOT = pathlib.Path(__file__).resolve().parents[1]
SEED = 20261214
STARTS = 50
TOOL_MASS = 3.4
MARGIN = 0.02
THRESHOLD = 0.8
LOWER = np.radians([-20.0, 0.0, -30.0, 0.0, 10.0])
UPPER = np.radians([90.0, 120.0, 30.0, 90.0, 120.0])
BOX_LOWER = np.array([0.25, -1.0, 0.8])
BOX_UPPER = np.array([0.70, 1.0, 1.5])
# Gamma_max (positive direction, negative direction): hip, knee, ankle, shoulder, elbow.
GAMMA_MAX = np.array([[150.0, 200.0], [100.0, 200.0], [40.0, 150.0], [60.0, 70.0], [60.0, 45.0]])


class Sagittal:
    def __init__(self):
        self.m = load_model("sagittal")
        foot = self.m["feet"]["right"]
        self.foot = foot
        self.model, self.e_map, self.l_map = build(self.m, foot["link"])
        self.data = self.model.createData()
        fwd, fwd_map, _ = build(self.m, -1)
        fdata = fwd.createData()
        # Neutral standing: zero posture with the heel on the ground.
        cfg = configuration(fwd, fwd_map, np.zeros(3), np.array([0, 0, 0, 1.0]), np.zeros(5))
        pin.forwardKinematics(fwd, fdata, cfg)
        pin.updateFramePlacements(fwd, fdata)
        heel = fdata.oMf[fwd.getFrameId("heel_right")].translation
        lift = np.array([0.0, 0.0, -heel[2]])
        root = fdata.oMi[fwd_map[foot["link"]]]
        self.root_pos = root.translation + lift
        self.root_quat = pin.Quaternion(root.rotation).coeffs()
        self.hand = self.model.getFrameId("hand_right")
        self.mass = sum(i.mass for i in self.model.inertias)
        heel_w = fdata.oMf[fwd.getFrameId("heel_right")].translation + lift
        toe_w = fdata.oMf[fwd.getFrameId("toe_right")].translation + lift
        self.polygon = half_planes(heel_w, toe_w, foot["half_width"])
        arm = load_model("arm")
        self.arm, self.arm_map, _ = build(arm, -1)
        self.arm_data = self.arm.createData()
        self.arm_hand = self.arm.getFrameId("hand_right")
        self.muscles, self.fits = muscle_model()
        self.cache = {}

    def evaluate(self, q):
        key = q.tobytes()
        if key in self.cache:
            return self.cache[key]
        model, data = self.model, self.data
        cfg = configuration(model, self.e_map, self.root_pos, self.root_quat, q)
        zero = np.zeros(model.nv)
        without = pin.rnea(model, data, cfg, zero, zero)
        pin.forwardKinematics(model, data, cfg)
        pin.updateFramePlacements(model, data)
        grip = data.oMf[self.hand].translation.copy()
        f = np.array([0.0, 0.0, -TOOL_MASS * GRAVITY])
        jid = self.l_map[self.m["hands"]["right"]["link"]]
        o_mi = data.oMi[jid]
        fext = [pin.Force.Zero() for _ in range(model.njoints)]
        fext[jid] = pin.Force(o_mi.rotation.T @ f, o_mi.rotation.T @ np.cross(grip - o_mi.translation, f))
        with_load = pin.rnea(model, data, cfg, zero, zero, fext)
        delta = np.array(joint_torques(model, self.e_map, with_load)) - np.array(joint_torques(model, self.e_map, without))
        com = pin.centerOfMass(model, data, cfg)
        cop = ((self.mass * com + TOOL_MASS * grip) / (self.mass + TOOL_MASS))[:2]
        out = {"delta": delta, "cop": cop, "part": grip, "capacity": self.ratio(q)}
        self.cache[key] = out
        return out

    def ratio(self, q):
        qa = np.array([q[3], 0.0, 0.0, q[4]])
        return self.arm_ratio(qa)

    def arm_ratio(self, qa):
        cfg = configuration(self.arm, self.arm_map, np.zeros(3), np.array([0, 0, 0, 1.0]), qa)
        pin.computeJointJacobians(self.arm, self.arm_data, cfg)
        pin.updateFramePlacements(self.arm, self.arm_data)
        jac = pin.getFrameJacobian(self.arm, self.arm_data, self.arm_hand, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        j = to_ergo_columns(self.arm, self.arm_map, jac, np.eye(3))[:3, 6:]
        return muscular(j, qa, self.muscles, self.fits)["ratio"]


def half_planes(heel, toe, w):
    """Outward normals n and offsets b (n . p <= b) of the sole rectangle."""
    h, t = heel[:2], toe[:2]
    along = (t - h) / np.linalg.norm(t - h)
    lateral = np.array([-along[1], along[0]])
    corners = [h - w * lateral, t - w * lateral, t + w * lateral, h + w * lateral]  # counter-clockwise
    planes = []
    for a, b in zip(corners, corners[1:] + corners[:1]):
        e = b - a
        n = np.array([e[1], -e[0]]) / np.linalg.norm(e)
        planes.append((n, float(n @ a)))
    return planes


def capacity_max(s):
    """Max of the capacity ratio over the sagittal arm: flexion 0-90 deg, elbow 0-120 deg."""
    best = (-1.0, None)
    for fl in np.radians(np.linspace(0.0, 90.0, 46)):
        for el in np.radians(np.linspace(0.0, 120.0, 61)):
            r = s.arm_ratio(np.array([fl, 0.0, 0.0, el]))
            if r > best[0]:
                best = (r, (fl, el))
    res = minimize(lambda x: -s.arm_ratio(np.array([x[0], 0.0, 0.0, x[1]])), best[1], method="L-BFGS-B", bounds=[(0.0, np.pi / 2), (0.0, np.radians(120.0))])
    return max(best[0], -res.fun)


def weights(delta):
    limit = np.where(delta >= 0.0, GAMMA_MAX[:, 0], GAMMA_MAX[:, 1])
    return np.abs(delta / limit)


def problem(s, w, m_max):
    def objective(q):
        d = s.evaluate(q)["delta"]
        return 0.5 * float(np.sum(w * d * d))

    def inequalities(q):
        e = s.evaluate(q)
        g = [b - MARGIN - n @ e["cop"] for n, b in s.polygon]
        g += list(e["part"] - BOX_LOWER) + list(BOX_UPPER - e["part"])
        g.append(e["capacity"] / m_max - THRESHOLD)
        return np.array(g)

    return objective, inequalities


def slsqp(s, q0, w, m_max):
    objective, inequalities = problem(s, w, m_max)
    t = time.perf_counter()
    res = minimize(objective, q0, method="SLSQP", bounds=list(zip(LOWER, UPPER)), constraints=[{"type": "ineq", "fun": inequalities}], options={"maxiter": 200, "ftol": 1e-12})
    elapsed = time.perf_counter() - t
    feasible = bool(np.all(inequalities(res.x) >= -1e-6) and np.all(res.x >= LOWER - 1e-9) and np.all(res.x <= UPPER + 1e-9))
    return {"solver": "scipy SLSQP", "q": [float(x) for x in res.x], "objective": float(res.fun), "success": bool(res.success), "feasible": feasible, "iterations": int(res.nit), "seconds": elapsed}


def ipopt(s, q0, w, m_max):
    try:
        from cyipopt import minimize_ipopt
    except ImportError:
        return None
    objective, inequalities = problem(s, w, m_max)
    t = time.perf_counter()
    res = minimize_ipopt(objective, q0, bounds=list(zip(LOWER, UPPER)), constraints=[{"type": "ineq", "fun": inequalities}], options={"tol": 1e-10, "print_level": 0, "sb": "yes"})
    elapsed = time.perf_counter() - t
    feasible = bool(np.all(inequalities(res.x) >= -1e-6))
    return {"solver": "IPOPT", "q": [float(x) for x in res.x], "objective": float(res.fun), "success": bool(res.success), "feasible": feasible, "iterations": int(res.nit), "seconds": elapsed}


def main():
    rng = np.random.default_rng(SEED)
    s = Sagittal()
    m_max = capacity_max(s)
    cases = []
    for _ in range(STARTS):
        q0 = rng.uniform(LOWER, UPPER)
        e = s.evaluate(q0)
        w = weights(e["delta"])
        runs = [r for r in (slsqp(s, q0, w, m_max), ipopt(s, q0, w, m_max)) if r]
        cases.append({"start": [float(x) for x in q0], "start_torques": [float(x) for x in e["delta"]], "weights": [float(x) for x in w], "runs": runs})
    out = ROOT / "data" / "posture"
    out.mkdir(parents=True, exist_ok=True)
    doc = {
        "generator": "tests/refgen/posture_ref.py",
        "pinocchio": pin.__version__,
        "numpy": np.__version__,
        "tool_mass": TOOL_MASS,
        "cop_margin": MARGIN,
        "threshold": THRESHOLD,
        "capacity_max": m_max,
        "lower": list(LOWER),
        "upper": list(UPPER),
        "box_lower": list(BOX_LOWER),
        "box_upper": list(BOX_UPPER),
        "foot_position": [float(x) for x in s.root_pos],
        "cases": cases,
    }
    (out / "sagittal.json").write_text(json.dumps(doc) + "\n")
    solved = [min((r for r in c["runs"] if r["feasible"]), key=lambda r: r["objective"], default=None) for c in cases]
    print(f"M_max {m_max:.6f}; {sum(r is not None for r in solved)}/{len(cases)} cases with a feasible reference; SLSQP median {np.median([c['runs'][0]['seconds'] for c in cases]) * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
