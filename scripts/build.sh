#!/usr/bin/env bash
# Sets up the dependencies (scripts/setup.sh) and builds granflow into build/ (Release, OpenMP).
# Extra arguments go to CMake's configure step, e.g. -DKokkos_ROOT=/opt/kokkos-cuda.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$here/scripts/setup.sh"
build="${GRANFLOW_BUILD_DIR:-$here/build}"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release "$@" >"$here/.deps/configure.log" 2>&1 ||
  { cat "$here/.deps/configure.log"; exit 1; }
cmake --build "$build" -j"$(nproc)"
