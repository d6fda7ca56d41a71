#!/usr/bin/env bash
# The installed package: `cmake --install` into a prefix of its own, then the package imported
# from there alone (no build tree, no SCOLE_DATA_DIR) finds the installed programs and data and
# gives the build tree's digest. Usage: installed_test.sh BUILD_DIR PYTHON
set -euo pipefail
build=$1 py=$2
work=$(mktemp -d /tmp/scole-pyinst-test.XXXXXX)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log" 2>&1 || { tail "$work/install.log"; echo "FAIL: cmake --install"; exit 1; }
site=$(find "$work/prefix" -name __init__.py -path '*/scole/__init__.py' -printf '%h\n' | head -1)
[ -n "$site" ] || { echo "FAIL: no scole package installed"; exit 1; }
code='import scole, sys; print(scole.__file__); print(scole.bin_dir()); print(scole.run("fig6_roll30_udc10", steps=100).digest); print(len(scole.modes(count=5).elastic_hz))'
inst=$(cd / && env -u SCOLE_DATA_DIR -u SCOLE_BIN_DIR PYTHONPATH="$(dirname "$site")" "$py" -c "$code")
tree=$(cd / && "$py" -c "$code")
echo "$inst"
[ "$(sed -n 1p <<<"$inst")" = "$site/__init__.py" ] || { echo "FAIL: imported the build tree's package"; exit 1; }
[ "$(sed -n 2p <<<"$inst")" = "$work/prefix/bin" ] || { echo "FAIL: the installed package's programs"; exit 1; }
[ "$(sed -n 3,4p <<<"$inst")" = "$(sed -n 3,4p <<<"$tree")" ] || { echo "FAIL: installed $inst, build tree $tree"; exit 1; }
