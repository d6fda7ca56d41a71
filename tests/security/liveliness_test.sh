#!/usr/bin/env bash
# Liveliness, launch wrappers and stale registry entries of a distributed run
# (docs/security.md). One case per call:
#   stop COMPONENT  the component's process is stopped (SIGSTOP) mid-run: the run fails naming
#                   it, "lease expired", within the lease + 10 % + teardown;
#   joined          the sensors join the run (started here, no PID known to the orchestrator,
#                   as on another host) and are stopped mid-run: the same, by the lease alone;
#   wrapper         every component through a [[launch]] command that forks
#                   (sh -c '{exe} {args}; true'): the run is ready and ends with the pinned
#                   digest;
#   orphans         the same wrappers; the orchestrator is killed (SIGKILL) mid-run: every
#                   component process ends on its own, saying that the grant writer is gone,
#                   within the lease + 10 % (asserted with room for a loaded machine); then
#                   `scole swap` to the dead run says its entry is stale and removes it;
#   stale           registry entries of a dead pid, of a pid used again, and of an entry not
#                   renewed within its lease are removed by the next `scole run` (a fresh one
#                   stays), and `scole swap` to one gives a clear error.
# Usage: liveliness_test.sh SCOLE SCENARIO_DIR VENDOR DOMAIN DIGESTS CASE [COMPONENT]
# Run it in a network namespace of its own (unshare -Urn), or on a DDS domain no one else
# uses (81..99). Every process started here is ended by its PID.
set -uo pipefail
exe=$1 dir=$2 vendor=$3 domain=$4 pinned=$5 case=$6 comp=${7:-}
name=fig6_roll30_udc10
want=$(awk -v n="$name" '$1 == n { print $2 }' "$pinned")
[ -n "$want" ] || { echo "FAIL: $name has no pinned digest in $pinned"; exit 1; }
bin=$(dirname "$exe")
out=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done
  rm -rf "$out"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; [ -f "$out/log" ] && tail -25 "$out/log"; exit 1; }
export SCOLE_RUN_REGISTRY="$out/registry"
run_id="live-$case$comp-$vendor-$$"
reg="$SCOLE_RUN_REGISTRY/$run_id.json"
now() { date +%s.%N; }

# A scenario file: fig6 with the [[launch]] table given.
scenario() {
  { cat "$dir/$name.toml"; printf '\n%s\n' "$1"; } >"$out/$name.toml"
  echo "$out/$name.toml"
}
# Waits (bounded) until the run has registered: then every member is ready and it steps.
await_registered() {
  local rpid=$1 i
  for ((i = 0; i < 3000; ++i)); do
    [ -f "$reg" ] && return 0
    kill -0 "$rpid" 2>/dev/null || return 1
    sleep 0.01  # polling a file written by another process
  done
  return 1
}
# The PIDs of the component processes of this run (their command line names the run).
component_pids() {
  ps -eo pid=,args= | awk -v id="$run_id" \
    '$2 ~ /scole-(plant|sensors|controller|maneuver|actuators)$/ && index($0, id) { print $1 }'
}
summary() { python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print(json.dumps(s.get('failure')))" "$out/run/summary.json"; }

case $case in
stop | joined)
  sc="$dir/$name.toml"
  [ "$case" = joined ] && { comp=sensors; sc=$(scenario $'[[launch]]\ncomponents = ["sensors"]\njoin = true'); }
  "$exe" run "$sc" --dds "$vendor" --domain "$domain" --run-id "$run_id" --no-dofs --no-plots \
    --realtime 1 --out "$out/run" >"$out/log" 2>&1 &
  rpid=$!
  pids+=("$rpid")
  if [ "$case" = joined ]; then
    v=$vendor
    [ "$vendor" = mixed ] && v=cyclone
    # The run key's file, written before any member starts (its path only on the command line).
    key="$SCOLE_RUN_REGISTRY/$run_id.key"
    for ((i = 0; i < 3000; ++i)); do
      [ -f "$key" ] || ! kill -0 "$rpid" 2>/dev/null && break
      sleep 0.01 # polling a file the orchestrator writes
    done
    [ -f "$key" ] || fail "the run key's file $key did not appear"
    "$bin/scole-sensors" --scenario "$sc" --run-id "$run_id" --domain "$domain" --dds "$v" \
      --key-file "$key" >"$out/sensors.log" 2>&1 &
    victim=$!
    pids+=("$victim")
  fi
  await_registered "$rpid" || fail "the run did not register"
  if [ "$case" = stop ]; then
    victim=$(ps -o pid=,args= --ppid "$rpid" | awk -v c="scole-$comp" '$2 ~ c"$" { print $1; exit }')
    [ -n "$victim" ] || fail "no $comp process among the run's children"
    pids+=("$victim")
  fi
  t0=$(now)
  kill -STOP "$victim"
  wait "$rpid"
  rc=$?
  t1=$(now)
  kill -KILL "$victim" 2>/dev/null
  f=$(summary)
  dt=$(echo "$t1 - $t0" | bc)
  echo "$case $comp ($vendor): SIGSTOP to exit $dt s (exit $rc): $f"
  [ "$rc" = 4 ] || fail "exit $rc, expected 4"
  echo "$f" | grep -q "\"component\": \"$comp\"" || fail "the failure does not name $comp: $f"
  echo "$f" | grep -q "lease expired" || fail "the failure's cause is not the lease: $f"
  # The lease (1 s) + 10 %, and the teardown (0.3 s) with room for a loaded machine.
  [ "$(echo "$dt <= 2.0" | bc)" = 1 ] || fail "SIGSTOP to exit took $dt s"
  ;;
wrapper | orphans)
  sc=$(scenario $'[[launch]]\ncomponents = ["plant", "sensors", "maneuver", "actuators", "controllers"]\ncommand = "sh -c \'{exe} {args}; true\'"')
  rt=2
  [ "$case" = orphans ] && rt=1
  "$exe" run "$sc" --dds "$vendor" --domain "$domain" --run-id "$run_id" --no-dofs --no-plots \
    --realtime "$rt" --out "$out/run" >"$out/log" 2>&1 &
  rpid=$!
  pids+=("$rpid")
  if [ "$case" = wrapper ]; then
    wait "$rpid"
    rc=$?
    [ "$rc" = 0 ] || fail "the run through forking wrappers exited $rc"
    got=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['digest'])" "$out/run/summary.json")
    echo "wrapper ($vendor): digest $got"
    [ "$got" = "$want" ] || fail "digest $got, pinned $want"
    exit 0
  fi
  await_registered "$rpid" || fail "the run did not register"
  mapfile -t comps < <(component_pids)
  pids+=("${comps[@]}")
  [ "${#comps[@]}" -ge 5 ] || fail "found ${#comps[@]} component processes, expected 5 or more"
  # Kills the orchestrator and times each component's end (its process gone, or a zombie: it
  # ended, and its parent, the wrapper, died with the orchestrator, so init reaps it, when it
  # gets to it) to the millisecond; gives up 5 s after the kill.
  python3 - "$rpid" "${comps[@]}" >"$out/ends" <<'PY'
import os, signal, sys, time
rpid, comps = int(sys.argv[1]), [int(p) for p in sys.argv[2:]]
def ended(p):
    try:
        with open(f"/proc/{p}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] == "Z"
    except FileNotFoundError:
        return True
t0 = time.monotonic()
os.kill(rpid, signal.SIGKILL)
left = set(comps)
while left and time.monotonic() - t0 < 5:
    for p in [p for p in left if ended(p)]:
        print(p, f"{time.monotonic() - t0:.3f}")
        left.discard(p)
    time.sleep(0.002)  # polling other processes' state
for p in left:
    print(p, "running")
PY
  wait "$rpid" 2>/dev/null
  ends=$(awk '{ printf "%s%s", sep, $2; sep = " " }' "$out/ends")
  last=$(awk '$2 != "running" && $2 > m { m = $2 } END { print m + 0 }' "$out/ends")
  left=$(awk '$2 == "running" { printf "%s ", $1 }' "$out/ends")
  echo "orphans ($vendor): ${#comps[@]} components ended ${ends} s after the orchestrator's SIGKILL (last ${last} s); left: ${left:-none}"
  grep -a "orchestrator is gone" "$out/log"
  [ -z "$left" ] || fail "still running 5 s after the orchestrator died: $left"
  # Each ended by itself, on its own finding: the grant writer's lease expired (or unmatched).
  gone=$(grep -ac "failed: the orchestrator is gone: its grant writer" "$out/log")
  [ "$gone" -ge "${#comps[@]}" ] || fail "$gone of ${#comps[@]} components say the orchestrator is gone"
  # The lease (1 s) + 10 % is what it takes (measured 1.02-1.06 s); asserted with room for a
  # loaded 2-core machine, where a process may wait hundreds of ms to be scheduled.
  [ "$(echo "$last <= 1.5" | bc)" = 1 ] || fail "the components took $last s to end"
  # Its registry entry was left behind: a swap to the run says it is stale and removes it.
  [ -f "$reg" ] || fail "no registry entry left behind (expected one to clean)"
  "$exe" swap --run "$run_id" --to controller --timeout-s 5 >"$out/swap.log" 2>&1
  rc=$?
  cat "$out/swap.log"
  [ "$rc" = 2 ] || fail "scole swap to the dead run exited $rc, expected 2"
  grep -q "stale" "$out/swap.log" || fail "scole swap does not say the entry is stale"
  [ ! -f "$reg" ] || fail "the stale entry is still there"
  ;;
stale)
  mkdir -p -m 0700 "$SCOLE_RUN_REGISTRY"  # the user's alone: a registry any other may write is refused
  sh -c 'exit 0' &
  dead=$!
  wait "$dead"
  start=$(awk '{ sub(/.*\) /, ""); split($0, f, " "); print f[20] }' /proc/$$/stat)
  entry() { printf '{"run_id":"%s","domain":%d,"dds":"cyclone","pid":%d,"pid_start":%s,"lease_ms":1000,"scenario":"x","steps":10}\n' "$1" "$domain" "$2" "$3" >"$SCOLE_RUN_REGISTRY/$1.json"; }
  entry dead "$dead" -1
  entry reused "$$" 1
  entry unrenewed "$$" "$start"
  touch -d '-1 minute' "$SCOLE_RUN_REGISTRY/unrenewed.json"
  entry fresh "$$" "$start"
  "$exe" swap --run dead --to controller --timeout-s 2 >"$out/swap.log" 2>&1
  rc=$?
  cat "$out/swap.log"
  [ "$rc" = 2 ] || fail "scole swap to a dead run exited $rc, expected 2"
  grep -q "run 'dead' is not going on: its registry entry .* was stale (its orchestrator (pid $dead) is gone)" \
    "$out/swap.log" || fail "scole swap's error does not say the entry is stale"
  "$exe" run "$dir/$name.toml" --dds "$vendor" --domain "$domain" --steps 20 --no-dofs \
    --no-plots --out "$out/run" >"$out/log" 2>&1 || fail "the run exited $?"
  cat "$out/log" | grep "stale"
  for e in dead reused unrenewed; do
    [ ! -f "$SCOLE_RUN_REGISTRY/$e.json" ] || fail "the stale entry '$e' is still there"
  done
  # The swap cleaned them first (and said so), the run found none left.
  grep -q "run reused .*another process's now" "$out/swap.log" || fail "the reused pid is not named"
  grep -q "run unrenewed .*did not renew it" "$out/swap.log" || fail "the unrenewed entry is not named"
  [ -f "$SCOLE_RUN_REGISTRY/fresh.json" ] || fail "a live entry was removed"
  ;;
*)
  echo "unknown case $case"
  exit 2
  ;;
esac
echo PASS
