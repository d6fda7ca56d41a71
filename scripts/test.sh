#!/usr/bin/env bash
# The whole test suite (ctest); its closing line says how many passed and failed.
set -euo pipefail
cd "$(dirname "$0")/.."
ctest --test-dir build --output-on-failure -j 2 --timeout 600
