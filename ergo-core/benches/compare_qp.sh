#!/usr/bin/env bash
# ergo's QP solver beside Clarabel, OSQP, QuadProg++ (native, one process)
# and DAQP (Python package, its own reported times), on the same problems.
#
# Needs: cmake (OSQP's build), pip install daqp numpy.
# Usage: ergo-core/benches/compare_qp.sh
set -euo pipefail
cd "$(dirname "$0")/qp-compare"
cargo run --release -q
echo
python3 daqp_times.py
