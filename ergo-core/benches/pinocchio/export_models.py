#!/usr/bin/env python3
"""Exports ergo's body presets as Pinocchio models for bench.cpp.

For each preset (sagittal, whole_body) it builds, with tests/refgen's
`build()`, the floating-base model and the model re-rooted at the right foot,
and writes into build/:

- <preset>_<floating|rfoot>.txt  the model (Pinocchio's text serialization);
- <preset>_<floating|rfoot>.map  what bench.cpp needs besides the model:
  nq, nv, idx_q / idx_v of each ergo joint (ergo order), contact frame ids,
  the Pinocchio joints carrying the right foot and right hand links;
- <preset>.expect                 bundle tau and overloading torques at ergo's
  posture(0), computed here, which bench.cpp checks itself against.

Before writing, it reloads the exported models and checks them against the
committed oracle tests/data/pinocchio/<preset>.json (first posture).

Usage: python3 export_models.py [out_dir]   (default: build/ next to this file)
"""

import json
import math
import pathlib
import sys

import numpy as np
import pinocchio as pin

REPO = pathlib.Path(__file__).resolve().parents[3]
sys.path.insert(0, str(REPO / "tests" / "refgen"))
from pinocchio_ref import (  # noqa: E402
    GRAVITY,
    build,
    configuration,
    hand_wrenches,
    joint_torques,
    load_model,
    to_ergo_force,
)

CONTACTS = ("hand_right", "hand_left", "heel_right", "toe_right", "heel_left", "toe_left")
HAND_FORCE = np.array([10.0, 0.0, -20.0])  # the bundle's right-hand force (workloads/mod.rs)
TOOL_MASS, TOOL_COM = 3.4, np.array([0.02, 0.0, -0.05])  # the polishing tool, right hand frame


def reload(model, path):
    model.saveToText(str(path))
    out = pin.Model()
    out.loadFromText(str(path))
    return out


def write_map(path, model, e2p, links, m):
    n = len(m["joints"])
    lines = [
        f"nq {model.nq}",
        f"nv {model.nv}",
        "idx_q " + " ".join(str(model.joints[e2p[e]].idx_q) for e in range(n)),
        "idx_v " + " ".join(str(model.joints[e2p[e]].idx_v) for e in range(n)),
        f"foot_joint_right {links[m['feet']['right']['link']]}",
        f"hand_joint_right {links[m['hands']['right']['link']]}",
    ]
    lines += [f"frame {c} {model.getFrameId(c)}" for c in CONTACTS if model.existFrame(c)]
    path.write_text("\n".join(lines) + "\n")


def posture0(n):
    """ergo's benches/workloads posture(0): nalgebra from_euler_angles(r, p, y) = Rz Ry Rx."""
    roll, pitch, yaw = 0.05 * math.sin(1.0), 0.0, 0.2
    rot = pin.utils.rotate("z", yaw) @ pin.utils.rotate("y", pitch) @ pin.utils.rotate("x", roll)
    q = np.array([0.9 * math.sin((i + 1) * 0.37) for i in range(n)])
    return np.array([0.1, -0.05, 0.95]), pin.Quaternion(rot).coeffs(), q


def overloading(m, fwd, fwd_map, fdata, foot, wrenches, q):
    """Right-stance overloading torques (ergo order); fdata holds the floating FK."""
    model, e_map, l_map = foot
    root = fdata.oMi[fwd_map[m["feet"]["right"]["link"]]]
    cfg = configuration(model, e_map, root.translation, pin.Quaternion(root.rotation).coeffs(), q)
    data = model.createData()
    zero = np.zeros(model.nv)
    without = pin.rnea(model, data, cfg, zero, zero).copy()
    pin.forwardKinematics(model, data, cfg)
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    for s, (f, mom) in wrenches.items():
        if s not in m["hands"]:  # hand_wrenches() lists both sides
            continue
        jid = l_map[m["hands"][s]["link"]]
        o = data.oMi[jid]
        p = o.act(model.frames[model.getFrameId(f"hand_{s}")].placement.translation)
        fext[jid] += pin.Force(o.rotation.T @ f, o.rotation.T @ (mom + np.cross(p - o.translation, f)))
    with_load = pin.rnea(model, data, cfg, zero, zero, fext)
    return np.array(joint_torques(model, e_map, with_load)) - np.array(joint_torques(model, e_map, without))


def floating_fk(fwd, fwd_map, pos, quat, q):
    data = fwd.createData()
    cfg = configuration(fwd, fwd_map, pos, quat, q)
    pin.computeJointJacobians(fwd, data, cfg)
    pin.updateFramePlacements(fwd, data)
    return data, cfg


def check_oracle(name, m, fwd, fwd_map, foot):
    """The exported models reproduce tests/data/pinocchio/<name>.json, first posture."""
    ref = json.loads((REPO / "tests" / "data" / "pinocchio" / f"{name}.json").read_text())["postures"][0]
    data, cfg = floating_fk(fwd, fwd_map, ref["position"], ref["quaternion"], ref["q"])
    rot = data.oMi[1].rotation
    com = pin.centerOfMass(fwd, data, cfg)
    grav = to_ergo_force(fwd, fwd_map, pin.computeGeneralizedGravity(fwd, data, cfg), rot)
    hw = ref["hand_wrench"]
    fid = fwd.getFrameId(f"hand_{hw['side']}")
    jac = pin.getFrameJacobian(fwd, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    jt = to_ergo_force(fwd, fwd_map, jac.T @ np.concatenate([hw["force"], hw["moment"]]), rot)
    errs = {
        "com": np.abs(com - ref["com"]).max(),
        "gravity": np.abs(grav - ref["gravity"]).max(),
        "static_torques": np.abs(grav - jt - ref["static_torques"]).max(),
    }
    hands = sorted(m["hands"])
    grips = {s: data.oMf[fwd.getFrameId(f"hand_{s}")].translation for s in hands}
    rots = {s: data.oMf[fwd.getFrameId(f"hand_{s}")].rotation for s in hands}
    for k, case in enumerate(ref["overloading"]):
        delta = overloading(m, fwd, fwd_map, data, foot, hand_wrenches(case["load"], grips, rots), ref["q"])
        errs[f"overloading[{k}]"] = np.abs(delta - case["single_support"]["right"]["delta"]).max()
    print(f"{name}: max |exported - oracle|: " + ", ".join(f"{k} {v:.1e}" for k, v in errs.items()))
    assert max(errs.values()) < 1e-9, errs


def expected(m, fwd, fwd_map, foot):
    """bundle tau (ergo order, base in world axes) and overloading torques at posture(0)."""
    pos, quat, q = posture0(len(m["joints"]))
    data, cfg = floating_fk(fwd, fwd_map, pos, quat, q)
    rot = data.oMi[1].rotation
    jac = pin.getFrameJacobian(fwd, data, fwd.getFrameId("hand_right"), pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    tau = pin.computeGeneralizedGravity(fwd, data, cfg) - jac[:3].T @ HAND_FORCE
    f = np.array([0.0, 0.0, -TOOL_MASS * GRAVITY])
    # One hand carries the tool: its weight at grip + R c, as a wrench at the grip.
    hand = data.oMf[fwd.getFrameId("hand_right")]
    wrench = {"right": (f, np.cross(hand.rotation @ TOOL_COM, f))}
    delta = overloading(m, fwd, fwd_map, data, foot, wrench, q)
    return to_ergo_force(fwd, fwd_map, tau, rot), delta


def main():
    out = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent / "build"
    out.mkdir(parents=True, exist_ok=True)
    for name in ("sagittal", "whole_body"):
        m = load_model(name)
        fwd, fwd_map, fwd_links = build(m, -1)
        foot, foot_map, foot_links = build(m, m["feet"]["right"]["link"])
        fwd = reload(fwd, out / f"{name}_floating.txt")
        foot = reload(foot, out / f"{name}_rfoot.txt")
        write_map(out / f"{name}_floating.map", fwd, fwd_map, fwd_links, m)
        write_map(out / f"{name}_rfoot.map", foot, foot_map, foot_links, m)
        check_oracle(name, m, fwd, fwd_map, (foot, foot_map, foot_links))
        tau, delta = expected(m, fwd, fwd_map, (foot, foot_map, foot_links))
        (out / f"{name}.expect").write_text(
            "tau " + " ".join(f"{x:.17g}" for x in tau) + "\noverloading " + " ".join(f"{x:.17g}" for x in delta) + "\n"
        )
    print(f"pinocchio {pin.__version__}: models written to {out}")


if __name__ == "__main__":
    main()
