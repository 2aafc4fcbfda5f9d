#!/usr/bin/env bash
# The control cycle replayed: the per-step time distribution (f64 and f32),
# then callgrind's exact instruction count of the listed steps (default: the
# worst steps of the f64 timing run and a typical one).
#
# Usage: ergo-cell/benches/cycle.sh [STEP ...]   (needs valgrind)
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=$(cargo bench -q -p ergo-cell --bench cycle --no-run --message-format=json 2>/dev/null |
  python3 -c 'import json,sys; print([m["executable"] for m in map(json.loads, sys.stdin) if m.get("executable") and "cycle" in m["executable"]][-1])')
timing=$("$bin")
echo "$timing"
"$bin" f32
steps=("$@")
if [ ${#steps[@]} -eq 0 ]; then
  mapfile -t steps < <(echo "$timing" | awk '/worst steps/ {on=1; next} on && /^ +[0-9]+:/ {sub(":", "", $1); print $1}' | head -4)
  steps+=(2000)
fi
out=$(mktemp)
printf '\n%-8s %14s  %s\n' step instructions what
for k in "${steps[@]}"; do
  what=$(valgrind --tool=callgrind --callgrind-out-file="$out" --toggle-collect='cycle::measure*' \
    "$bin" icount "$k" 2>/dev/null)
  printf '%-8s %14s  %s\n' "$k" "$(awk '/^totals:/ {print $2}' "$out")" "$what"
done
rm -f "$out"
