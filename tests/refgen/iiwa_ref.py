#!/usr/bin/env python3
"""Reference data for ergo_core::robot::iiwa, computed with Pinocchio.

Builds the LBR iiwa 14 R820 directly through Pinocchio's API (pin.Model,
addJoint, appendBodyToJoint, addFrame) from the published parameters that
ergo uses (iiwa_stack `iiwa14.xacro`: joint placements, masses, CoMs,
inertias; flange 0.045 m past joint 7), with a tool (TCP offset and a
point-mass payload in the flange frame), and writes for random
configurations and velocities: the TCP pose, the Jacobian at the TCP
(LOCAL_WORLD_ALIGNED), the CRBA mass matrix, the generalised gravity and
nonLinearEffects with zero gravity (the Coriolis torques C(q, qd) qd).

Usage: pip install pin numpy; python3 tests/refgen/iiwa_ref.py
"""

import json
import pathlib

import numpy as np
import pinocchio as pin

ROOT = pathlib.Path(__file__).resolve().parents[1]
SEED = 20261212
CONFIGS = 40
GRAVITY = np.array([0.0, 0.0, -9.81])
H = np.pi / 2

# (translation, roll-pitch-yaw) of joint i in link i-1 (iiwa14.xacro).
PLACEMENTS = [
    ([0, 0, 0.1575], [0, 0, 0]),
    ([0, 0, 0.2025], [H, 0, 2 * H]),
    ([0, 0.2045, 0], [H, 0, 2 * H]),
    ([0, 0, 0.2155], [H, 0, 0]),
    ([0, 0.1845, 0], [-H, 2 * H, 0]),
    ([0, 0, 0.2155], [H, 0, 0]),
    ([0, 0.081, 0], [-H, 2 * H, 0]),
]
# (mass, CoM, principal inertia about the CoM) of link i (iiwa14.xacro).
INERTIALS = [
    (4.0, [0, -0.03, 0.12], [0.1, 0.09, 0.02]),
    (4.0, [0.0003, 0.059, 0.042], [0.05, 0.018, 0.044]),
    (3.0, [0, 0.03, 0.13], [0.08, 0.075, 0.01]),
    (2.7, [0, 0.067, 0.034], [0.03, 0.01, 0.029]),
    (1.7, [0.0001, 0.021, 0.076], [0.02, 0.018, 0.005]),
    (1.8, [0, 0.0006, 0.0004], [0.005, 0.0036, 0.0047]),
    (0.3, [0, 0, 0.02], [0.001, 0.001, 0.001]),
]
FLANGE = 0.045
RANGE = np.radians([170, 120, 170, 120, 170, 120, 175])

# The tool of the test: TCP 0.1 m out and tilted, a 1.5 kg payload.
TOOL_XYZ = [0.01, -0.02, 0.1]
TOOL_RPY = [0.2, -0.1, 0.3]
PAYLOAD_MASS = 1.5
PAYLOAD_COM = [0.005, 0.01, 0.06]


def placement(xyz, rpy):
    return pin.SE3(pin.rpy.rpyToMatrix(np.array(rpy, float)), np.array(xyz, float))


def build(payload):
    model = pin.Model()
    parent = 0
    for i, ((xyz, rpy), (m, com, inertia)) in enumerate(zip(PLACEMENTS, INERTIALS)):
        parent = model.addJoint(parent, pin.JointModelRZ(), placement(xyz, rpy), f"A{i + 1}")
        model.appendBodyToJoint(
            parent, pin.Inertia(m, np.array(com, float), np.diag(inertia)), pin.SE3.Identity()
        )
    flange = pin.SE3(np.eye(3), np.array([0, 0, FLANGE]))
    if payload:
        point = pin.Inertia(PAYLOAD_MASS, np.array(PAYLOAD_COM, float), np.zeros((3, 3)))
        model.appendBodyToJoint(parent, point, flange)
    tcp = flange * placement(TOOL_XYZ, TOOL_RPY)
    frame = model.addFrame(pin.Frame("tcp", parent, 0, tcp, pin.FrameType.OP_FRAME))
    model.gravity.linear = GRAVITY
    return model, frame


def case(model, frame, q, qd):
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    pose = data.oMf[frame]
    jac = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)
    mass = pin.crba(model, data, q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    gravity = pin.computeGeneralizedGravity(model, data, q)
    model.gravity.linear = np.zeros(3)
    coriolis = pin.nonLinearEffects(model, data, q, qd)
    model.gravity.linear = GRAVITY
    return {
        "q": q.tolist(),
        "qd": qd.tolist(),
        "tcp_position": pose.translation.tolist(),
        "tcp_rotation": pose.rotation.flatten().tolist(),
        "jacobian": jac.flatten().tolist(),
        "mass_matrix": mass.flatten().tolist(),
        "gravity": gravity.tolist(),
        "coriolis": coriolis.tolist(),
    }


def main():
    rng = np.random.default_rng(SEED)
    out = {
        "pinocchio": pin.__version__,
        "gravity": GRAVITY.tolist(),
        "tool": {
            "xyz": TOOL_XYZ,
            "rpy": TOOL_RPY,
            "payload_mass": PAYLOAD_MASS,
            "payload_com": PAYLOAD_COM,
        },
        "cases": {},
    }
    for name, payload in (("bare", False), ("tool", True)):
        model, frame = build(payload)
        if not payload:
            # The bare arm's TCP is the flange.
            frame = model.addFrame(
                pin.Frame("flange", model.njoints - 1, 0,
                          pin.SE3(np.eye(3), np.array([0, 0, FLANGE])), pin.FrameType.OP_FRAME)
            )
        cases = []
        for _ in range(CONFIGS):
            q = rng.uniform(-RANGE, RANGE)
            qd = rng.uniform(-1.5, 1.5, 7)
            cases.append(case(model, frame, q, qd))
        out["cases"][name] = cases
    path = ROOT / "data" / "iiwa" / "reference.json"
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
