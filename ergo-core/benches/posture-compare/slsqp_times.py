#!/usr/bin/env python3
"""scipy SLSQP on ergo's sagittal posture problem, timed.

The problem is tests/refgen/posture_ref.py's (Pinocchio kinematics and
RNEA, numpy muscular manipulability): the same as ergo's bench workload
(benches/workloads/posture.rs). Prints the wall time of one SLSQP solve from
the bench's start posture (median of 20), and the median over the 50 start
postures of the reference data, with the time of one objective-plus-
constraints evaluation, so Python's overhead per evaluation can be read off.

Usage: pip install pin numpy scipy; python3 ergo-core/benches/posture-compare/slsqp_times.py
"""

import pathlib
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[3] / "tests" / "refgen"))
from posture_ref import LOWER, SEED, STARTS, UPPER, Sagittal, capacity_max, problem, slsqp, weights  # noqa: E402


def main():
    s = Sagittal()
    m_max = capacity_max(s)
    start = np.radians([10.0, 20.0, 10.0, 45.0, 90.0])
    w = weights(s.evaluate(start)["delta"])
    runs = []
    for _ in range(20):
        s.cache.clear()
        runs.append(slsqp(s, start, w, m_max))
    t = statistics.median(r["seconds"] for r in runs)
    print(f"scipy SLSQP, bench start: {t * 1e6:.0f} us median of 20, {runs[0]['iterations']} iterations, objective {runs[0]['objective']:.6f}")
    objective, inequalities = problem(s, w, m_max)
    q = start.copy()
    n = 2000
    t0 = time.perf_counter()
    for k in range(n):
        q[4] = start[4] + 1e-9 * k  # defeat the cache
        objective(q)
        inequalities(q)
    per = (time.perf_counter() - t0) / n
    print(f"one evaluation (objective + constraints, Pinocchio + numpy): {per * 1e6:.1f} us")
    rng = np.random.default_rng(SEED)
    times = []
    for _ in range(STARTS):
        q0 = rng.uniform(LOWER, UPPER)
        s.cache.clear()
        wq = weights(s.evaluate(q0)["delta"])
        times.append(slsqp(s, q0, wq, m_max)["seconds"])
    print(f"scipy SLSQP over the {STARTS} reference starts: median {statistics.median(times) * 1e3:.1f} ms, max {max(times) * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
