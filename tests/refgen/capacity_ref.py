#!/usr/bin/env python3
"""Reference data for ergo's capacity kernels (manipulability, arm torques).

- Arm Jacobians and the joint torques of peternel2021 eq. 6, tau = J^T f + g,
  from Pinocchio on the right-arm preset (tests/data/models/arm.json, written
  by `cargo run -p ergo-tests --bin export-models`), for random postures and
  endpoint forces.
- Muscular manipulability (kim2021 eq. 16-18) of the ten-muscle arm
  (tests/data/models/arm_muscles.json): numpy fits each moment arm's
  quadratic to the raw MoBL samples itself (np.polyfit), builds J_m, the
  fibre lengths and F_hill, J^+T with numpy's pinv, K, and its eigenvalues
  with numpy's eigh.
- Manipulability from numpy: SVD of the positional (3x4) and full (6x4) arm
  Jacobians and of random 6x7 matrices; w = sqrt(det(J J^T)); the radii of
  the velocity and force ellipsoids along random unit directions,
  (d^T (J J^T)^-1 d)^(-1/2) with numpy's inverse where J J^T is invertible,
  and (d^T J J^T d)^(-1/2).

Usage: pip install pin numpy; python3 tests/refgen/capacity_ref.py
"""

import json
import pathlib

import numpy as np
import pinocchio as pin

from pinocchio_ref import GRAVITY, build, configuration, load_model, to_ergo_columns

ROOT = pathlib.Path(__file__).resolve().parents[1]
SEED = 20261213
POSTURES = 120
MATRICES = 100


def svd_record(j, rng):
    u, s, _ = np.linalg.svd(j)
    r = j.shape[0]
    sigma = np.zeros(r)
    sigma[: len(s)] = s
    jjt = j @ j.T
    w = float(np.sqrt(max(np.linalg.det(jjt), 0.0)))
    d = rng.normal(size=r)
    d /= np.linalg.norm(d)
    invertible = np.linalg.matrix_rank(j) == r
    rec = {
        "matrix": [[float(x) for x in row] for row in j],
        "sigma": [float(x) for x in sigma],
        "u": [[float(x) for x in row] for row in u],
        "w": w,
        "direction": [float(x) for x in d],
        "force_radius": float(1.0 / np.sqrt(d @ jjt @ d)),
    }
    if invertible:
        rec["velocity_radius"] = float(1.0 / np.sqrt(d @ np.linalg.inv(jjt) @ d))
    return rec


def muscle_model():
    data = json.loads((ROOT / "data" / "models" / "arm_muscles.json").read_text())
    fits = []
    for m in data["muscles"]:
        coeffs = []
        for samples in m["samples"]:
            if samples:
                deg, mm = np.array(samples).T
                coeffs.append(np.polyfit(np.radians(deg), mm / 1000.0, 2)[::-1])  # c0, c1, c2
            else:
                coeffs.append(np.zeros(3))
        fits.append(coeffs)
    return data, fits


def muscular(j3, q, data, fits):
    ref = np.array(data["reference"])
    gamma = data["width"]
    rows, hill = [], []
    for m, coeffs in zip(data["muscles"], fits):
        r = [c[0] + c[1] * x + c[2] * x * x for c, x in zip(coeffs, q)]
        integral = lambda c, a, b: sum(c[k] * (b ** (k + 1) - a ** (k + 1)) / (k + 1) for k in range(3))
        dl = -sum(integral(c, a, b) for c, a, b in zip(coeffs, ref, q))
        phi = np.radians(m["pennation_deg"])
        l = 1.0 + dl / (m["optimal_length"] * np.cos(phi))
        rows.append(r)
        hill.append(m["max_force"] * np.exp(-((l - 1.0) ** 2) / gamma) * np.cos(phi))
    jm = np.array(rows)
    a = np.linalg.pinv(j3).T @ jm.T @ np.diag(hill)
    k = a @ a.T
    lam = np.linalg.eigh(k)[0][::-1]
    return {"k": [[float(x) for x in row] for row in k], "eigenvalues": [float(x) for x in lam], "ratio": float(lam[2] / lam[0])}


def main():
    rng = np.random.default_rng(SEED)
    m = load_model("arm")
    model, ergo_map, _ = build(m, -1)
    data = model.createData()
    hand = model.getFrameId("hand_right")
    identity = np.array([0.0, 0.0, 0.0, 1.0])
    data_m, fits = muscle_model()
    postures = []
    lo = np.radians([-30.0, 0.0, -60.0, 10.0])
    hi = np.radians([150.0, 120.0, 60.0, 140.0])
    for _ in range(POSTURES):
        q = rng.uniform(lo, hi)
        cfg = configuration(model, ergo_map, np.zeros(3), identity, q)
        pin.computeJointJacobians(model, data, cfg)
        pin.updateFramePlacements(model, data)
        jac = pin.getFrameJacobian(model, data, hand, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        j = to_ergo_columns(model, ergo_map, jac, np.eye(3))[:, 6:]
        g = to_ergo_columns(model, ergo_map, pin.computeGeneralizedGravity(model, data, cfg)[None, :], np.eye(3))[0, 6:]
        f = rng.uniform(-50.0, 50.0, size=3)
        tau = g + j[:3].T @ f
        postures.append(
            {
                "q": [float(x) for x in q],
                "hand": [float(x) for x in data.oMf[hand].translation],
                "jacobian": [[float(x) for x in row] for row in j],
                "force": [float(x) for x in f],
                "torque": [float(x) for x in tau],
                "positional": svd_record(j[:3], rng),
                "full": svd_record(j, rng),
                "muscular": muscular(j[:3], q, data_m, fits),
            }
        )
    matrices = [svd_record(rng.normal(scale=0.5, size=(6, 7)), rng) for _ in range(MATRICES)]
    out = ROOT / "data" / "capacity"
    out.mkdir(parents=True, exist_ok=True)
    (out / "arm.json").write_text(
        json.dumps({"generator": "tests/refgen/capacity_ref.py", "pinocchio": pin.__version__, "numpy": np.__version__, "gravity": GRAVITY, "postures": postures, "matrices_6x7": matrices})
        + "\n"
    )


if __name__ == "__main__":
    main()
