#!/usr/bin/env bash
# Configures and builds into build/ (Release; 2 parallel jobs, the machine has 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DSCOLE_WERROR="$werror"
cmake --build build -j "${SCOLE_JOBS:-2}"
