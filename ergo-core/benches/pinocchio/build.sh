#!/usr/bin/env bash
# Pinocchio's times on ergo's bench workloads (see bench.cpp).
#
# Needs: pip install pin cmeel-eigen   (cmeel-eigen 3.4.1: what the wheels were built against)
#        a C++17 compiler (g++ or $CXX)
#
# Usage: ./build.sh            exports the models, builds build/bench, runs it
#        HEADER_ONLY=1 ./build.sh   compiles Pinocchio's algorithms into the bench
#                                   instead of calling the wheel's libpinocchio_default
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="$here/build"
py="${PYTHON:-python3}"
mkdir -p "$out"

# The cmeel prefix holding pinocchio's, Eigen's and boost's headers and libraries.
prefix=""
IFS=: read -ra dirs <<< "$("$py" -m cmeel cmake 2>/dev/null)"
for d in "${dirs[@]}"; do
  [[ -d "$d/include/pinocchio" && -d "$d/include/eigen3" ]] && prefix="$d" && break
done
[[ -n "$prefix" ]] || { echo "no cmeel prefix with pinocchio and eigen3 headers: pip install pin cmeel-eigen" >&2; exit 1; }

"$py" "$here/export_models.py" "$out" >&2

# Definitions from the wheel's lib/cmake/pinocchio/pinocchioTargets.cmake
# (pinocchio_headers and pinocchio_default). No -march=native: the wheel's
# library is built for generic x86-64 and Eigen's alignment must match it.
defs=(-DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
      -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12)
[[ "${HEADER_ONLY:-0}" == 1 ]] || defs+=(-DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION)
flags=(-std=c++17 -O3 -DNDEBUG "${defs[@]}")
echo "${CXX:-g++} ${flags[*]}" >&2
"${CXX:-g++}" "${flags[@]}" \
  -isystem "$prefix/include" -isystem "$prefix/include/eigen3" -isystem "$prefix/include/pinocchio/deprecated" \
  "$here/bench.cpp" -o "$out/bench" \
  -L"$prefix/lib" -Wl,-rpath,"$prefix/lib" -lpinocchio_default -lboost_serialization

"$out/bench" "$out"
