#!/usr/bin/env bash
# The Pinocchio anchor: Pinocchio 4.1's ABA on the occupant
# mechanism for n = 3 (free-flyer torso 1, spherical joints to torso 2 and 3, a 3-dof
# translation for the extensible neck, a spherical joint to the head; nv = 18), timed
# over 1,000 random inputs, to set beside `cargo bench -p occupant-tests --bench
# dynamics -- dynamics_n3/forward_dynamics_generated`. Outside the product and not run
# by CI. Needs Python 3 with venv and g++; everything else (Pinocchio, Boost and Eigen's
# headers) comes from PyPI into a venv: `pin` and `cmeel-eigen`, the cmeel packaging
# Pinocchio's wheels are built with. EIGEN_INCLUDE overrides the Eigen headers.
# `run.sh --bench [FILTER]` instead runs the criterion bench with Pinocchio's ABA for
# n = 1..10 linked in (xtask/pinocchio/aba_ffi.cpp), side by side with the kernels.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
work="${PINOCCHIO_WORK:-/tmp/occupant-pinocchio}"
mkdir -p "$work"
if [ ! -x "$work/venv/bin/python" ]; then
  python3 -m venv "$work/venv"
  "$work/venv/bin/pip" install -q "pin==4.1.0"
fi
if ! "$work/venv/bin/pip" show -q cmeel-eigen >/dev/null 2>&1; then
  "$work/venv/bin/pip" install -q "cmeel-eigen==3.4.1"
fi
prefix="$("$work/venv/bin/python" -c 'import cmeel, os; print(os.path.join(os.path.dirname(cmeel.__file__), "..", "cmeel.prefix"))' 2>/dev/null || true)"
if [ -z "$prefix" ] || [ ! -d "$prefix/include/pinocchio" ]; then
  prefix="$(ls -d "$work"/venv/lib/python3*/site-packages/cmeel.prefix | head -1)"
fi
eigen="${EIGEN_INCLUDE:-$prefix/include/eigen3}"
if [ ! -d "$eigen/Eigen" ]; then
  echo "Eigen headers not found at $eigen (cmeel-eigen's install failed?): set EIGEN_INCLUDE" >&2
  exit 1
fi
if [ "${1:-}" = "--bench" ]; then
  # Pinocchio's ABA for n = 1..10 in the same criterion run as the generated kernels
  # (tests/build.rs compiles aba_ffi.cpp against this prefix); extra arguments filter.
  shift
  cd "$here/../.."
  export OCCUPANT_PINOCCHIO_PREFIX="$prefix" EIGEN_INCLUDE="$eigen"
  exec cargo bench -p occupant-tests --bench dynamics -- "${@:-pinocchio_aba|forward_dynamics_by_n|solve_by_n|dynamics_n3/forward_dynamics}"
fi
g++ -O3 -march=native -DNDEBUG -std=c++17 -w \
  -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
  "$here/aba_occupant.cpp" -I"$prefix/include" -I"$eigen" \
  -L"$prefix/lib" -lpinocchio_default -Wl,-rpath,"$prefix/lib" -o "$work/aba_occupant"
"$work/aba_occupant"
