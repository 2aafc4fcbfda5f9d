#!/usr/bin/env bash
# Instruction counts of every observation kernel under callgrind (host,
# release profile): one valgrind run per kernel, counting only inside
# `icount::measure`. Deterministic for a given binary.
#
# Usage: ergo-core/benches/icount.sh   (needs valgrind)
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo bench -q -p ergo-core --bench icount --no-run 2>/dev/null
bin=$(cargo bench -q -p ergo-core --bench icount --no-run --message-format=json 2>/dev/null |
  python3 -c 'import json,sys; print([m["executable"] for m in map(json.loads, sys.stdin) if m.get("executable") and "icount" in m["executable"]][-1])')
out=$(mktemp)
printf '%-11s %-4s %-20s %10s\n' preset type kernel instructions
"$bin" list | while read -r preset scalar kernel; do
  valgrind --tool=callgrind --callgrind-out-file="$out" --toggle-collect='icount::measure*' \
    "$bin" "$preset" "$scalar" "$kernel" 2>&1 >/dev/null | grep -q Collected
  printf '%-11s %-4s %-20s %10s\n' "$preset" "$scalar" "$kernel" "$(awk '/^totals:/ {print $2}' "$out")"
done
rm -f "$out"
