#!/usr/bin/env python3
"""Moment arms of the ten arm muscles in MoBL-ARMS v4.1, as ergo-core's
`muscle::MOBL` table carries them: r = -dL/dq by central finite differences
(+-0.25 deg; a forward step at a coordinate's lower limit), after
re-assembling the model so that its shoulder-girdle couplings follow.

OpenSim's `computeMomentArm` is not used: with the model's coupler
constraints it returns an "effective" moment arm that differs for the
pectoralis (opensim-core issue #3805).

Needs: pip install opensim (4.6); the model file MOBL_ARMS_41.osim (Saul et
al. 2014), e.g. from the history of github.com/aikkala/user-in-the-box,
path UIB/envs/mobl_arms/models/MOBL_ARMS_41.osim (commit edc205d7).
Usage: python3 tests/refgen/mobl_moment_arms.py path/to/MOBL_ARMS_41.osim

Coordinates: elv_angle 0 is the frontal (abduction) plane and 90 the
sagittal (flexion) plane; shoulder_elv is the elevation in that plane;
shoulder_rot positive is internal rotation; forearm and wrist at 0.
"""

import sys

import numpy as np
import opensim as osim

DEG = np.pi / 180
MUSCLES = ["DELT1", "DELT2", "PECM2", "BICshort", "TRIlong", "BIClong", "TRIlat", "TRImed", "BRD", "BRA"]


def main(path):
    model = osim.Model(path)
    state = model.initSystem()
    coords = model.getCoordinateSet()
    muscles = model.getMuscles()
    names = [n for n in MUSCLES if muscles.contains(n)]

    def pose(**angles):
        base = dict(elv_angle=0, shoulder_elv=0, shoulder_rot=0, elbow_flexion=0, pro_sup=0, deviation=0, flexion=0)
        base.update(angles)
        for k, v in base.items():
            coords.get(k).setValue(state, v * DEG, False)
        model.assemble(state)
        model.realizePosition(state)

    def moment_arms(coord, q0, fixed, h=0.25):
        forward = q0 - h < coords.get(coord).getRangeMin() / DEG
        pose(**{**fixed, coord: q0 + h})
        plus = {n: muscles.get(n).getLength(state) for n in names}
        pose(**{**fixed, coord: q0 if forward else q0 - h})
        minus = {n: muscles.get(n).getLength(state) for n in names}
        step = (h if forward else 2 * h) * DEG
        return {n: -(plus[n] - minus[n]) / step * 1000 for n in names}

    cases = [
        ("flexion", "shoulder_elv", [0, 30, 60, 90], dict(elv_angle=90, elbow_flexion=90)),
        ("abduction", "shoulder_elv", [0, 30, 60, 90], dict(elv_angle=0, elbow_flexion=90)),
        ("rotation", "shoulder_rot", [-45, 0, 45], dict(elv_angle=0, shoulder_elv=0, elbow_flexion=90)),
        ("elbow", "elbow_flexion", [0, 30, 60, 90, 120], dict(elv_angle=90)),
    ]
    for label, coord, angles, fixed in cases:
        rows = [moment_arms(coord, q, fixed) for q in angles]
        print(f"{label} ({coord} at {angles} deg), mm:")
        for n in names:
            print(f"  {n:8s} " + " / ".join(f"{r[n]:.1f}" for r in rows))


if __name__ == "__main__":
    main(sys.argv[1])
