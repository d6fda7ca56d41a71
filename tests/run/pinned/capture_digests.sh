#!/usr/bin/env bash
# Prints "<scenario> <digest>" for every shipped scenario, run in process: the list that
# tests/run/pinned/digests.txt pins. Usage: capture_digests.sh SCOLE_EXE SCENARIO_DIR
set -euo pipefail
exe=$1
dir=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for f in "$dir"/*.toml; do
  name=$(basename "$f" .toml)
  "$exe" run "$f" --inprocess --no-plots --out "$out/$name" >/dev/null
  digest=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["digest"])' "$out/$name/summary.json")
  echo "$name $digest"
done
