#!/usr/bin/env python3
"""Reference values for ergo's robot-side control kernels (kim2019 eq. 8-10).

- Cartesian inertia Λ = (J M⁻¹ Jᵀ)⁻¹ for random 6×7 Jacobians J and random
  SPD mass matrices M (numpy.linalg.inv).
- Double-diagonalisation damping (Albu-Schäffer et al. 2003, biomech.md §8):
  the generalised eigenproblem K v = w Λ v by scipy.linalg.eigh(K, Λ)
  (which normalises Vᵀ Λ V = I), Q = V⁻ᵀ, D = Q diag(2ζ√w) Qᵀ, for the
  kim2019 stiffness diag(1500, 1500, 1500, 150, 150, 150) and a random SPD K.
- The full impedance torques τ = Jᵀ F + (I − Jᵀ Λ J M⁻¹) τ0 with the pose
  error's rotation vector from scipy.spatial.transform.Rotation.
- The damped pseudo-inverse wrench F = (J Jᵀ + λ² I)⁻¹ J τ (λ = 0 also by
  numpy.linalg.pinv(Jᵀ) τ).
- The quintic s = 10τ³ − 15τ⁴ + 6τ⁵ and its derivatives (numpy.polyder).

Usage: pip install numpy scipy; python3 tests/refgen/control_ref.py
"""

import json
import pathlib

import numpy as np
import scipy
import scipy.linalg
from scipy.spatial.transform import Rotation

ROOT = pathlib.Path(__file__).resolve().parents[1]
SEED = 20261212
ZETA = 0.7
K_KIM = np.diag([1500.0, 1500.0, 1500.0, 150.0, 150.0, 150.0])


def spd(rng, n, lo, hi):
    q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    m = q @ np.diag(rng.uniform(lo, hi, size=n)) @ q.T
    return (m + m.T) / 2


def damping(k, lam, zeta):
    w, v = scipy.linalg.eigh(k, lam)
    q = np.linalg.inv(v).T
    return q @ np.diag(2 * zeta * np.sqrt(w)) @ q.T, w


def pose(rng):
    t = rng.uniform(-0.5, 0.5, size=3)
    quat = Rotation.from_rotvec(rng.uniform(-1.0, 1.0, size=3)).as_quat()  # x y z w
    return t, quat


def impedance_case(rng, j, m, lam):
    actual, desired = pose(rng), pose(rng)
    twist = rng.normal(size=6) * 0.2
    q, qd, q_null = rng.normal(size=7), rng.normal(size=7) * 0.3, rng.normal(size=7)
    ra = Rotation.from_quat(actual[1])
    rd = Rotation.from_quat(desired[1])
    err = np.concatenate([desired[0] - actual[0], (rd * ra.inv()).as_rotvec()])
    d, _ = damping(K_KIM, lam, ZETA)
    wrench = K_KIM @ err + d @ (twist - j @ qd)
    kn = 100.0 * np.eye(7)
    dn, _ = damping(kn, m, ZETA)
    tau0 = kn @ (q_null - q) - dn @ qd
    null = tau0 - j.T @ lam @ j @ np.linalg.solve(m, tau0)
    return {
        "actual_translation": actual[0].tolist(),
        "actual_quaternion_xyzw": actual[1].tolist(),
        "desired_translation": desired[0].tolist(),
        "desired_quaternion_xyzw": desired[1].tolist(),
        "desired_twist": twist.tolist(),
        "q": q.tolist(),
        "qd": qd.tolist(),
        "q_null": q_null.tolist(),
        "pose_error": err.tolist(),
        "wrench": wrench.tolist(),
        "null_torque": null.tolist(),
        "torque": (j.T @ wrench + null).tolist(),
        "damping": d.tolist(),
    }


def arm_case(rng):
    j = rng.normal(size=(6, 7))
    m = spd(rng, 7, 0.05, 3.0)
    lam = np.linalg.inv(j @ np.linalg.inv(m) @ j.T)
    lam = (lam + lam.T) / 2
    k_rand = spd(rng, 6, 10.0, 2000.0)
    d_kim, w_kim = damping(K_KIM, lam, ZETA)
    d_rand, w_rand = damping(k_rand, lam, ZETA)
    tau = rng.normal(size=7) * 5.0
    return {
        "jacobian": j.tolist(),
        "mass_matrix": m.tolist(),
        "lambda": lam.tolist(),
        "k_random": k_rand.tolist(),
        "damping_kim": d_kim.tolist(),
        "w_kim": sorted(w_kim.tolist(), reverse=True),
        "damping_random": d_rand.tolist(),
        "w_random": sorted(w_rand.tolist(), reverse=True),
        "tau_ext": tau.tolist(),
        "wrench_exact": (np.linalg.pinv(j.T) @ tau).tolist(),
        "wrench_damped_0_1": np.linalg.solve(j @ j.T + 0.01 * np.eye(6), j @ tau).tolist(),
        "impedance": impedance_case(rng, j, m, lam),
    }


def quintic(duration, times):
    s = np.array([6.0, -15.0, 10.0, 0.0, 0.0, 0.0])  # in τ, highest power first
    ds, dds = np.polyder(s), np.polyder(s, 2)
    out = []
    for t in times:
        tau = min(max(t / duration, 0.0), 1.0)
        out.append({
            "t": t,
            "s": float(np.polyval(s, tau)),
            "rate": float(np.polyval(ds, tau) / duration),
            "acceleration": float(np.polyval(dds, tau) / duration**2),
        })
    return out


def main():
    rng = np.random.default_rng(SEED)
    duration = 2.5
    data = {
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "zeta": ZETA,
        "k_kim_diagonal": np.diag(K_KIM).tolist(),
        "arms": [arm_case(rng) for _ in range(20)],
        "quintic_duration": duration,
        "quintic": quintic(duration, [-0.5, 0.0, 0.1, 0.4, 0.9, 1.25, 1.7, 2.2, 2.5, 3.0]),
    }
    out = ROOT / "data" / "control" / "reference.json"
    out.write_text(json.dumps(data, indent=1) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
