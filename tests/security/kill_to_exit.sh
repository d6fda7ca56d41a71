#!/usr/bin/env bash
# Measures, for each component, the time from kill -9 of its process mid-run to the exit of
# `scole run` (a measurement for docs/security.md, not a test: it prints one line each).
# Usage: kill_to_exit.sh SCOLE SCENARIO VENDOR. Run it in a network namespace of its own.
set -uo pipefail
exe=$1 scenario=$2 vendor=$3
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
export SCOLE_RUN_REGISTRY="$out/registry"
for comp in plant sensors controller maneuver actuators; do
  run_id="kill-$comp-$$"
  # Paced in real time, so that the kill lands mid-run.
  "$exe" run "$scenario" --dds "$vendor" --run-id "$run_id" --no-dofs --out "$out/$comp" \
    --realtime >"$out/$comp.log" 2>&1 &
  rpid=$!
  # The run registers once it steps: then its children are all up.
  while [ ! -f "$SCOLE_RUN_REGISTRY/$run_id.json" ] && kill -0 "$rpid" 2>/dev/null; do
    sleep 0.05
  done
  sleep 1  # mid-run
  victim=$(ps -o pid=,args= --ppid "$rpid" | awk -v c="scole-$comp" '$2 ~ c"$" { print $1; exit }')
  t0=$(date +%s.%N)
  kill -9 "$victim"
  wait "$rpid"
  rc=$?
  t1=$(date +%s.%N)
  printf '%s: kill -9 to exit %.2f s (exit %d)\n' "$comp" "$(echo "$t1 - $t0" | bc)" "$rc"
done
