#!/usr/bin/env python3
"""DAQP on the problems qp-compare wrote to out/problems.json, timed by
DAQP's own reported setup and solve times (its Python call overhead is not
counted). Cold solves; the warm case warm-starts each solve from the
previous active set (`sense` = 1 on active constraints).

Usage: pip install daqp numpy; python3 daqp_times.py
"""

import json
import pathlib

import daqp
import numpy as np

HERE = pathlib.Path(__file__).resolve().parent


def daqp_problem(p):
    n = len(p["f"])
    h = np.array(p["h"], dtype=float)
    a = np.array(p["a"], dtype=float).reshape(-1, n)
    bu = np.concatenate([p["xu"], p["bu"]]).astype(float)
    bl = np.concatenate([p["xl"], p["bl"]]).astype(float)
    sense = np.where(np.isclose(bu, bl), 5, 0).astype(np.int32)
    return h, np.array(p["f"], dtype=float), a, bu, bl, sense


def run(problems, reference=None):
    times, iters, err, within = [], [], 0.0, 0
    for k, p in enumerate(problems):
        h, f, a, bu, bl, sense = daqp_problem(p)
        x, _, flag, info = daqp.solve(h, f, a, bu, bl, sense)
        times.append((info["setup_time"] + info["solve_time"]) * 1e6)
        iters.append(info["iterations"])
        ref = p.get("x") if reference is None else reference[k]
        if ref is not None and flag >= 1:
            e = np.max(np.abs(np.array(x) - ref)) / (1 + np.max(np.abs(ref)))
            err = max(err, e)
            within += e <= 1e-6
    t = np.array(times)
    return np.median(t), np.percentile(t, 99), t.max(), int(np.median(iters)), err, within


def main():
    data = json.loads((HERE / "out" / "problems.json").read_text())
    print("| case | solver | median µs | p99 µs | max µs | iterations (median) | max error |")
    print("|---|---|---:|---:|---:|---:|---:|")
    m, p99, mx, it, e, _ = run(data["cold"])
    print(f"| cold n = 20, m = 40 | DAQP (own setup + solve time) | {m:.2f} | {p99:.2f} | {mx:.2f} | {it} | {e:.1e} |")
    base = data["warm"]["base"]
    h, _, a, bu, bl, sense = daqp_problem(base)
    times, iters = [], []
    for f in data["warm"]["f"]:
        x, _, flag, info = daqp.solve(h, np.array(f), a, bu, bl, sense)
        sense = np.where(np.array(info["lam"]) != 0, 1, 0).astype(np.int32) | np.where(np.isclose(bu, bl), 5, 0).astype(np.int32)
        times.append(info["solve_time"] * 1e6)
        iters.append(info["iterations"])
    t = np.array(times)
    print(f"| warm f drift | DAQP (own solve time, warm active set) | {np.median(t):.2f} | {np.percentile(t, 99):.2f} | {t.max():.2f} | {int(np.median(iters))} | – |")
    for name, p in zip(("hand load, 4 contacts", "hand load, 8 contacts"), data["hand_load"]):
        m, p99, mx, it, _, _ = run([p] * 1000, reference=[None] * 1000)
        print(f"| {name} | DAQP (own setup + solve time) | {m:.2f} | {p99:.2f} | {mx:.2f} | {it} | – |")
    print()
    print("| κ | DAQP solved within 1e-6 | median µs |")
    print("|---|---:|---:|")
    for s in data["sweep"]:
        m, _, _, _, _, within = run(s["problems"])
        print(f"| 1e{int(round(np.log10(s['kappa'])))} | {within} | {m:.1f} |")


if __name__ == "__main__":
    main()
