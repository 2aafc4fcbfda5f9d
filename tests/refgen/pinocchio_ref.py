#!/usr/bin/env python3
"""Reference data for ergo's observation layer, computed with Pinocchio.

Reads the body presets exported by `cargo run -p ergo-tests --bin export-models`
(tests/data/models/*.json), builds the same trees in Pinocchio and writes, for
random postures, everything the Rust tests compare against:

- joint frames, contact frames (grip, heel, toe), their geometric Jacobians
  (LOCAL_WORLD_ALIGNED), the whole-body CoM, its Jacobian and the
  generalised gravity G(q), all converted to ergo's base-velocity convention
  (base linear and angular velocity in world axes);
- static torques G - J_hand^T w under a random hand wrench;
- overloading joint torques "the physical way": Pinocchio models re-rooted at
  the supporting foot (a free-flyer at the foot, each joint between the foot
  and the pelvis reversed with a negated axis so its angle and torque keep
  ergo's sign), static torques by RNEA with and without the hand loads.

Usage: pip install pin numpy; python3 tests/refgen/pinocchio_ref.py
"""

import json
import pathlib

import numpy as np
import pinocchio as pin

ROOT = pathlib.Path(__file__).resolve().parents[1]
GRAVITY = 9.81
SEED = 20261212
POSTURES = 60
SIDES = ("left", "right")


def load_model(name):
    return json.loads((ROOT / "data" / "models" / f"{name}.json").read_text())


def tiny_inertia(mass, com):
    # Static quantities do not depend on rotational inertia; Pinocchio needs one.
    return pin.Inertia(mass, np.array(com), np.eye(3) * 1e-6)


def zero_pose_positions(m):
    """Absolute zero-posture positions of every link frame (base = -1 at 0)."""
    pos = {-1: np.zeros(3)}
    for i, j in enumerate(m["joints"]):
        pos[i] = pos[j["parent"]] + np.array(j["origin"])
    return pos


def link_points(m):
    """Named contact points per link, in the link frame."""
    pts = {}
    for s, h in m["hands"].items():
        pts.setdefault(h["link"], []).append((f"hand_{s}", h["grip"]))
    for s, f in m["feet"].items():
        pts.setdefault(f["link"], []).append((f"heel_{s}", f["heel"]))
        pts.setdefault(f["link"], []).append((f"toe_{s}", f["toe"]))
    return pts


def mass_com(m, link):
    if link == -1:
        return m["base"]["mass"], np.array(m["base"]["com"])
    j = m["joints"][link]
    return j["mass"], np.array(j["com"])


def build(m, root):
    """A Pinocchio model of ergo model `m` with a free-flyer at link `root`.

    Returns the model and, per ergo joint, its Pinocchio joint id, plus the
    Pinocchio joint id carrying each ergo link.
    """
    pos = zero_pose_positions(m)
    points = link_points(m)
    n = len(m["joints"])
    neighbours = {k: [] for k in range(-1, n)}
    for i, j in enumerate(m["joints"]):
        # (other link, ergo joint, forward?)
        neighbours[j["parent"]].append((i, i, True))
        neighbours[i].append((j["parent"], i, False))
    model = pin.Model()
    frame_at = {}  # ergo link -> absolute zero-pose position of its Pinocchio joint frame
    pin_joint_of_link = {}
    pin_joint_of_ergo = {}

    def attach(link, joint_id, frame_pos):
        mass, com = mass_com(m, link)
        link_pos = pos[link]
        model.appendBodyToJoint(joint_id, tiny_inertia(mass, com + link_pos - frame_pos), pin.SE3.Identity())
        for name, p in points.get(link, []):
            model.addFrame(pin.Frame(name, joint_id, 0, pin.SE3(np.eye(3), np.array(p) + link_pos - frame_pos), pin.FrameType.OP_FRAME))
        frame_at[link] = frame_pos
        pin_joint_of_link[link] = joint_id

    jid = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), f"root_{root}")
    attach(root, jid, pos[root])
    stack = [root]
    seen = {root}
    while stack:
        parent = stack.pop()
        for other, e, forward in neighbours[parent]:
            if other in seen:
                continue
            seen.add(other)
            axis = np.array(m["joints"][e]["axis"])
            at = pos[e]  # the joint centre is at the ergo child frame origin
            if not forward:
                axis = -axis
            placement = pin.SE3(np.eye(3), at - frame_at[parent])
            jid = model.addJoint(pin_joint_of_link[parent], pin.JointModelRevoluteUnaligned(axis), placement, m["joints"][e]["name"])
            pin_joint_of_ergo[e] = jid
            attach(other, jid, at)
            stack.append(other)
    model.gravity = pin.Motion(np.array([0, 0, -GRAVITY]), np.zeros(3))
    return model, pin_joint_of_ergo, pin_joint_of_link


def configuration(model, ergo_to_pin, base_pos, base_quat, q):
    cfg = np.zeros(model.nq)
    cfg[0:3] = base_pos
    cfg[3:7] = base_quat  # x y z w
    for e, jid in ergo_to_pin.items():
        cfg[model.joints[jid].idx_q] = q[e]
    return cfg


def to_ergo_columns(model, ergo_to_pin, mat, rot):
    """Reorders joint columns to ergo's order, base columns to world axes."""
    n = len(ergo_to_pin)
    out = np.zeros((mat.shape[0], 6 + n))
    out[:, 0:3] = mat[:, 0:3] @ rot.T
    out[:, 3:6] = mat[:, 3:6] @ rot.T
    for e, jid in ergo_to_pin.items():
        out[:, 6 + e] = mat[:, model.joints[jid].idx_v]
    return out


def to_ergo_force(model, ergo_to_pin, tau, rot):
    n = len(ergo_to_pin)
    out = np.zeros(6 + n)
    out[0:3] = rot @ tau[0:3]
    out[3:6] = rot @ tau[3:6]
    for e, jid in ergo_to_pin.items():
        out[6 + e] = tau[model.joints[jid].idx_v]
    return out


def joint_torques(model, ergo_to_pin, tau):
    return [float(tau[model.joints[jid].idx_v]) for e, jid in sorted(ergo_to_pin.items())]


def random_quaternion(rng):
    v = rng.normal(size=4)
    return v / np.linalg.norm(v)


def hand_wrenches(load, grips, rots):
    """World wrenches at the grip points: the tool shared by eta, plus interaction wrenches.

    The tool (mass m, CoM c in the frame of hand `tool.hand`) weighs
    F = (0, 0, -m g) at p_t = grip + R c. Hand j takes eta_j F at its grip and
    the couple eta_j (p_t - sum_k eta_k p_k) x F, so the hands together carry
    exactly the tool's weight and its moment.
    """
    out = {s: (np.zeros(3), np.zeros(3)) for s in SIDES}
    tool = load.get("tool")
    if tool:
        f = np.array([0.0, 0.0, -tool["mass"] * GRAVITY])
        p_t = grips[tool["hand"]] + rots[tool["hand"]] @ np.array(tool["com"])
        eta = dict(zip(SIDES, tool["eta"]))
        p_bar = sum(eta[s] * grips[s] for s in SIDES if eta[s] != 0.0)
        for s in SIDES:
            if eta[s] != 0.0:
                out[s] = (out[s][0] + eta[s] * f, out[s][1] + eta[s] * np.cross(p_t - p_bar, f))
    for w in load.get("wrenches", []):
        s = w["side"]
        out[s] = (out[s][0] + np.array(w["force"]), out[s][1] + np.array(w["moment"]))
    return out


def random_load(rng, hands):
    load = {}
    kind = rng.integers(0, 3)
    if kind in (0, 2):
        hand = hands[rng.integers(0, len(hands))]
        eta = [0.0, 0.0]
        if len(hands) == 2 and rng.random() < 0.4:
            a = float(rng.uniform(0.2, 0.8))
            eta = [a, 1.0 - a]
        else:
            eta[SIDES.index(hand)] = 1.0
        load["tool"] = {
            "hand": hand,
            "mass": float(rng.uniform(0.5, 8.0)),
            "com": [float(x) for x in rng.uniform(-0.1, 0.1, size=3)],
            "eta": eta,
        }
    if kind in (1, 2):
        load["wrenches"] = [
            {
                "side": hands[rng.integers(0, len(hands))],
                "force": [float(x) for x in rng.uniform(-40, 40, size=3)],
                "moment": [float(x) for x in rng.uniform(-5, 5, size=3)],
            }
        ]
    return load


def matrix(a):
    return [[float(x) for x in row] for row in np.atleast_2d(a)]


def generate(name, rng):
    m = load_model(name)
    n = len(m["joints"])
    fwd, fwd_map, fwd_links = build(m, -1)
    data = fwd.createData()
    feet = {s: build(m, f["link"]) for s, f in m["feet"].items()}
    hands = sorted(m["hands"].keys())
    postures = []
    for _ in range(POSTURES):
        base_pos = rng.uniform([-0.5, -0.5, 0.8], [0.5, 0.5, 1.1])
        base_quat = random_quaternion(rng)
        q = rng.uniform(-1.5, 1.5, size=n)
        cfg = configuration(fwd, fwd_map, base_pos, base_quat, q)
        pin.forwardKinematics(fwd, data, cfg)
        pin.updateFramePlacements(fwd, data)
        pin.computeJointJacobians(fwd, data, cfg)
        rot = data.oMi[1].rotation
        origins = [list(map(float, data.oMi[fwd_map[e]].translation)) for e in range(n)]
        rotations = [list(map(float, data.oMi[fwd_map[e]].rotation.flatten())) for e in range(n)]
        frames, jacobians, frame_rot = {}, {}, {}
        for f in fwd.frames:
            if f.name.startswith(("hand_", "heel_", "toe_")):
                fid = fwd.getFrameId(f.name)
                frames[f.name] = list(map(float, data.oMf[fid].translation))
                frame_rot[f.name] = data.oMf[fid].rotation.copy()
                jac = pin.getFrameJacobian(fwd, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
                jacobians[f.name] = matrix(to_ergo_columns(fwd, fwd_map, jac, rot))
        com = pin.centerOfMass(fwd, data, cfg)
        jcom = pin.jacobianCenterOfMass(fwd, data, cfg)
        grav = pin.computeGeneralizedGravity(fwd, data, cfg)
        side = hands[rng.integers(0, len(hands))]
        wf = rng.uniform(-40, 40, size=3)
        wm = rng.uniform(-5, 5, size=3)
        jh = np.array(jacobians[f"hand_{side}"])
        static = to_ergo_force(fwd, fwd_map, grav, rot) - jh.T @ np.concatenate([wf, wm])
        grips = {s: np.array(frames[f"hand_{s}"]) for s in hands}
        rots = {s: frame_rot[f"hand_{s}"] for s in hands}
        overloading = []
        for _case in range(2):
            load = random_load(rng, hands)
            wrenches = hand_wrenches(load, grips, rots)
            per_stance = {}
            for stance, (model, e_map, l_map) in feet.items():
                foot_link = m["feet"][stance]["link"]
                root_jid = fwd_map[foot_link]
                root = data.oMi[root_jid]
                rcfg = configuration(model, e_map, root.translation, pin.Quaternion(root.rotation).coeffs(), q)
                rdata = model.createData()
                zero = np.zeros(model.nv)
                without = pin.rnea(model, rdata, rcfg, zero, zero)
                pin.forwardKinematics(model, rdata, rcfg)
                fext = [pin.Force.Zero() for _ in range(model.njoints)]
                for s in hands:
                    f, mom = wrenches[s]
                    hand_link = m["hands"][s]["link"]
                    jid = l_map[hand_link]
                    oMi = rdata.oMi[jid]
                    p = np.array(frames[f"hand_{s}"])
                    # The wrench acts on the body; RNEA's fext is the force of the
                    # environment on the body, in the joint frame, about its origin.
                    n_o = mom + np.cross(p - oMi.translation, f)
                    fext[jid] = fext[jid] + pin.Force(oMi.rotation.T @ f, oMi.rotation.T @ n_o)
                with_load = pin.rnea(model, rdata, rcfg, zero, zero, fext)
                wo = joint_torques(model, e_map, without)
                wt = joint_torques(model, e_map, with_load)
                per_stance[stance] = {
                    "without": wo,
                    "with": wt,
                    "delta": [a - b for a, b in zip(wt, wo)],
                }
            overloading.append({"load": load, "single_support": per_stance})
        postures.append(
            {
                "position": list(map(float, base_pos)),
                "quaternion": list(map(float, base_quat)),
                "q": list(map(float, q)),
                "joint_origins": origins,
                "joint_rotations": rotations,
                "frames": frames,
                "jacobians": jacobians,
                "com": list(map(float, com)),
                "com_jacobian": matrix(to_ergo_columns(fwd, fwd_map, jcom, rot)),
                "gravity": list(map(float, to_ergo_force(fwd, fwd_map, grav, rot))),
                "hand_wrench": {"side": side, "force": list(map(float, wf)), "moment": list(map(float, wm))},
                "static_torques": list(map(float, static)),
                "overloading": overloading,
            }
        )
    return {
        "generator": "tests/refgen/pinocchio_ref.py",
        "pinocchio": pin.__version__,
        "seed": SEED,
        "gravity": GRAVITY,
        "model": name,
        "postures": postures,
    }


def main():
    rng = np.random.default_rng(SEED)
    out = ROOT / "data" / "pinocchio"
    out.mkdir(parents=True, exist_ok=True)
    for name in ("sagittal", "whole_body"):
        (out / f"{name}.json").write_text(json.dumps(generate(name, rng)) + "\n")


if __name__ == "__main__":
    main()
