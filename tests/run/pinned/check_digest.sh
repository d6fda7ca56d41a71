#!/usr/bin/env bash
# Runs one shipped scenario over one transport and compares its digest with the pinned one.
# The figures are not drawn: the digest does not depend on them, and tests/analysis checks them.
# Usage: check_digest.sh SCOLE_EXE SCENARIO_DIR NAME TRANSPORT(inprocess|cyclone|fastdds|mixed) DIGESTS
set -euo pipefail
exe=$1 dir=$2 name=$3 transport=$4 pinned=$5
want=$(awk -v n="$name" '$1 == n { print $2 }' "$pinned")
if [ -z "$want" ]; then
  echo "FAIL: $name has no pinned digest in $pinned (add it with capture_digests.sh)"
  exit 1
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
export SCOLE_RUN_REGISTRY="$out/registry"
if [ "$transport" = inprocess ]; then
  "$exe" run "$dir/$name.toml" --inprocess --no-dofs --no-plots --out "$out/run" >"$out/log" 2>&1 || { cat "$out/log"; exit 1; }
else
  "$exe" run "$dir/$name.toml" --dds "$transport" --no-dofs --no-plots --out "$out/run" >"$out/log" 2>&1 || { cat "$out/log"; exit 1; }
fi
got=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["digest"])' "$out/run/summary.json")
if [ "$got" != "$want" ]; then
  echo "FAIL: $name over $transport: digest $got, pinned $want"
  exit 1
fi
echo "$name over $transport: $got (pinned)"
