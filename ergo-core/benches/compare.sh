#!/usr/bin/env bash
# ergo (criterion, f64) and Pinocchio (C++, benches/pinocchio) on the same
# models, postures and quantities, back to back in one run; prints the
# medians and the ratio Pinocchio / ergo.
#
# Needs: pip install pin cmeel-eigen; a C++17 compiler.
# Usage: ergo-core/benches/compare.sh
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cd "$root"
workloads="bundle|fk_all_jacobians|com_jacobian|overloading_from_q"
cargo bench -q -p ergo-core --bench observation -- --warm-up-time 2 --measurement-time 5 \
  "^(sagittal|whole_body)_f64/($workloads)\$" >/dev/null 2>&1
pin=$("$here/pinocchio/build.sh" 2>/dev/null)
python3 - "$root/target/criterion" <<PY
import json, sys
pin = {}
for line in """$pin""".splitlines():
    preset, workload, ns = line.split()
    pin[(preset, workload)] = float(ns)
print(f"{'preset':<11} {'workload':<20} {'ergo f64 (ns)':>14} {'Pinocchio (ns)':>15} {'Pinocchio/ergo':>15}")
for preset in ("sagittal", "whole_body"):
    for w in "$workloads".split("|"):
        est = json.load(open(f"{sys.argv[1]}/{preset}_f64/{w}/new/estimates.json"))
        ergo = est["median"]["point_estimate"]
        p = pin[(preset, w)]
        print(f"{preset:<11} {w:<20} {ergo:>14.1f} {p:>15.1f} {p / ergo:>15.2f}")
PY
