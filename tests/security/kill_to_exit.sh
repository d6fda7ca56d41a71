#!/usr/bin/env bash
# Measures, for each component, the time from kill -9 (or, with SIGNAL=STOP, SIGSTOP) of its
# process mid-run to the exit of `scole run` (a measurement for docs/security.md, not a test:
# it prints one line each, with the failure the run stated).
# Usage: kill_to_exit.sh SCOLE SCENARIO VENDOR [SIGNAL] [DOMAIN]. Run it in a network namespace
# of its own.
set -uo pipefail
exe=$1 scenario=$2 vendor=$3 sig=${4:-KILL} domain=${5:-97}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
export SCOLE_RUN_REGISTRY="$out/registry"
for comp in plant sensors controller maneuver actuators; do
  run_id="kill-$comp-$$"
  # Paced in real time, so that the kill lands mid-run.
  "$exe" run "$scenario" --dds "$vendor" --domain "$domain" --run-id "$run_id" --no-dofs \
    --out "$out/$comp" --realtime 1 >"$out/$comp.log" 2>&1 &
  rpid=$!
  # The run registers once it steps; then wait for 100 steps in the record (mid-run).
  while kill -0 "$rpid" 2>/dev/null; do
    [ -f "$SCOLE_RUN_REGISTRY/$run_id.json" ] && [ -f "$out/$comp/record.csv" ] &&
      [ "$(wc -l <"$out/$comp/record.csv")" -gt 100 ] && break
    sleep 0.01  # polling files another process writes
  done
  victim=$(ps -o pid=,args= --ppid "$rpid" | awk -v c="scole-$comp" '$2 ~ c"$" { print $1; exit }')
  t0=$(date +%s.%N)
  kill -"$sig" "$victim"
  wait "$rpid"
  rc=$?
  t1=$(date +%s.%N)
  kill -KILL "$victim" 2>/dev/null
  cause=$(grep -o 'FAILED: .*' "$out/$comp.log" | head -1)
  printf '%s: kill -%s to exit %.2f s (exit %d) %s\n' "$comp" "$sig" "$(echo "$t1 - $t0" | bc)" "$rc" "$cause"
done
