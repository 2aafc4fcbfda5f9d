#!/usr/bin/env bash
# ergo's posture optimiser beside scipy's SLSQP on the same sagittal problem,
# in one run: criterion for ergo, then the Python timings, then ergo's
# iteration counts.
#
# Needs: pip install pin numpy scipy.
# Usage: ergo-core/benches/compare_posture.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo bench -q -p ergo-core --bench posture -- posture_sagittal_f64 2>/dev/null | grep -E '^posture|time:'
echo
python3 ergo-core/benches/posture-compare/slsqp_times.py
echo
cargo bench -q -p ergo-core --bench icount -- posture f64 report 2>/dev/null
