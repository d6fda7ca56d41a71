#!/usr/bin/env bash
# Measures kill -9 of a component on another "host" to the exit of `scole run`, across three
# network namespaces (scripts/netns.sh): the orchestrator in PREFIX_c, plant, sensors,
# maneuver and actuators in PREFIX_a, the controllers in PREFIX_b (the layout of
# netns_run_test.sh), Cyclone DDS or mixed, over the unicast profile. A measurement for
# docs/security.md, not a test: one line per kill, then min / median / max per component.
#
#   netns_kill_to_exit.sh SCOLE SOURCE_DIR [DDS [REPEATS [MODE]]]
#
# DDS: cyclone (default) or mixed. REPEATS: kills per component (default 3). MODE:
#   launch  every component started by the orchestrator through `ip netns exec` [[launch]]
#           templates (the wrapper execs: the orchestrator's child is the component, so its
#           waitpid sees the death, as on one host);
#   joined  the victim joins the run (`join = true`), started here in its host: the
#           orchestrator has no PID of it, only its liveliness lease and its endpoints tell
#           (a component on another machine, however it was started).
# Each run is fig6_roll30_udc10 paced in real time (--realtime 1); the kill lands once 100
# steps are recorded. Needs root (ip netns); creates its own namespaces (sckx<PID>_*), which
# keep every packet inside them, and deletes them on exit; every process it started is ended
# by its PID. Domain 230.
set -uo pipefail
shopt -u patsub_replacement 2>/dev/null || true

[[ $# -ge 2 ]] || {
  echo "usage: $0 SCOLE SOURCE_DIR [cyclone|mixed [REPEATS [launch|joined]]]" >&2
  exit 2
}
SCOLE="$1" SOURCE_DIR="$2" DDS="${3:-cyclone}" REPEATS="${4:-3}" MODE="${5:-launch}"
NETNS="$SOURCE_DIR/scripts/netns.sh"
BIN="$(dirname "$SCOLE")"
readonly DOMAIN=230 NAME=fig6_roll30_udc10
[[ "$DDS" == cyclone || "$DDS" == mixed ]] || { echo "DDS: cyclone or mixed, not '$DDS'" >&2; exit 2; }
[[ "$MODE" == launch || "$MODE" == joined ]] || { echo "MODE: launch or joined, not '$MODE'" >&2; exit 2; }
[[ "$REPEATS" =~ ^[1-9][0-9]*$ ]] || { echo "REPEATS: a positive integer, not '$REPEATS'" >&2; exit 2; }
# shellcheck source=netns_lib.sh
source "$(dirname "$0")/netns_lib.sh"

prefix="sckx$$"
work=""
pids=()
log() { echo "netns_kill_to_exit: $*" >&2; }
skip() { log "cannot measure: $*"; exit 77; }
netns() { bash "$NETNS" "$@"; }
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  [[ -z "$work" ]] || rm -rf "$work"
  netns down "$prefix" >/dev/null 2>&1 || true
}
trap cleanup EXIT
trap 'exit 130' INT TERM

require_netns "$prefix"
remove_stale_runs sckx
work="$(mktemp -d "${TMPDIR:-/tmp}/scole_netns_kill.XXXXXX")"
[[ "$work" =~ ^[A-Za-z0-9_./-]+$ ]] || { log "work directory '$work' has characters a template cannot hold"; exit 1; }
netns up "$prefix" >/dev/null
netns config "$prefix" "$work/cfg" >/dev/null
export SCOLE_RUN_REGISTRY="$work/registry"

host_of() { case "$1" in controller) echo b ;; *) echo a ;; esac; }
vendor_of() {
  [[ "$DDS" == mixed ]] || { echo cyclone; return; }
  case "$1" in plant | sensors) echo cyclone ;; *) echo fastdds ;; esac
}
# launch_table COMPONENTS HOST LOG: start COMPONENTS in PREFIX_HOST; the shell logs
# "name PID" to LOG and execs the component (ip netns exec and env exec too).
launch_table() {
  cat <<EOF

[[launch]]
components = [$1]
command = "ip netns exec ${prefix}_$2 sh -c 'echo {component} \$\$ >> $3; exec env SCOLE_CONFIG_DIR=${work}/cfg/$2 \\"\$0\\" \\"\$@\\"' {exe} {args}"
EOF
}
now() { date +%s.%N; }

declare -A times
for comp in plant sensors controller maneuver actuators; do
  for ((r = 1; r <= REPEATS; ++r)); do
    run_id="kx-$comp-$r-$$"
    base="$work/$comp.$r"
    hosts_log="$base.hosts.log"
    : >"$hosts_log"
    a='"plant", "sensors", "maneuver", "actuators"' b='"controllers"'
    joined=""
    if [[ "$MODE" == joined ]]; then
      joined=$comp
      [[ "$comp" == controller ]] && b="" || a=$(sed "s/\"$comp\"//; s/, ,/,/; s/^, //; s/, \$//" <<<"$a")
    fi
    {
      cat "$SOURCE_DIR/scenarios/$NAME.toml"
      launch_table "$a" a "$hosts_log"
      [[ -z "$b" ]] || launch_table "$b" b "$hosts_log"
      if [[ -n "$joined" ]]; then
        printf '\n[[launch]]\ncomponents = ["%s"]\njoin = true\n' "$([[ $comp == controller ]] && echo controllers || echo "$comp")"
      fi
    } >"$base.toml"
    ip netns exec "${prefix}_c" env SCOLE_CONFIG_DIR="$work/cfg/c" \
      "$SCOLE" run "$base.toml" --dds "$DDS" --dds-profile unicast --domain "$DOMAIN" \
      --run-id "$run_id" --out "$base.out" --no-dofs --realtime 1 >"$base.log" 2>&1 &
    rpid=$!
    pids+=("$rpid")
    victim=""
    if [[ -n "$joined" ]]; then
      h=$(host_of "$comp")
      # The run key's file, written before any member starts (the path alone is passed on).
      key="$SCOLE_RUN_REGISTRY/$run_id.key"
      for ((i = 0; i < 3000; ++i)); do
        [[ -f "$key" ]] || ! kill -0 "$rpid" 2>/dev/null && break
        sleep 0.01  # polling a file the orchestrator writes
      done
      ip netns exec "${prefix}_$h" env SCOLE_CONFIG_DIR="$work/cfg/$h" \
        "$BIN/scole-$comp" --scenario "$base.toml" --run-id "$run_id" --domain "$DOMAIN" \
        --dds "$(vendor_of "$comp")" --dds-profile unicast --key-file "$key" >"$base.$comp.log" 2>&1 &
      victim=$!
      pids+=("$victim")
    fi
    # Mid-run: the run registered (it steps) and 100 steps are in the record.
    for ((i = 0; i < 6000; ++i)); do
      kill -0 "$rpid" 2>/dev/null || break
      [[ -f "$SCOLE_RUN_REGISTRY/$run_id.json" && -f "$base.out/record.csv" ]] &&
        (($(wc -l <"$base.out/record.csv") > 100)) && break
      sleep 0.01  # polling files another process writes
    done
    if [[ -z "$victim" ]]; then
      name=$comp
      [[ "$comp" == controller ]] && name=$(awk '$1 != "plant" && $1 != "sensors" && $1 != "maneuver" && $1 != "actuators" { print $1; exit }' "$hosts_log")
      victim=$(awk -v n="$name" '$1 == n { p = $2 } END { print p }' "$hosts_log")
    fi
    if ! kill -0 "$rpid" 2>/dev/null || [[ -z "$victim" ]]; then
      log "$comp #$r: the run did not get to step 100 (or no PID of $comp); its log:"
      tail -5 "$base.log" >&2
      continue
    fi
    t0=$(now)
    kill -KILL "$victim"
    # (bash's note of a killed background job, the joined victim, goes to /dev/null)
    { wait "$rpid"; } 2>/dev/null
    rc=$?
    t1=$(now)
    [[ -z "$joined" ]] || wait "$victim" 2>/dev/null
    dt=$(echo "$t1 - $t0" | bc)
    times[$comp]+="$dt "
    cause=$(python3 -c "import json,sys; f=json.load(open(sys.argv[1])).get('failure') or {}; print(f.get('component'), f.get('step'), '|', f.get('cause'))" "$base.out/summary.json" 2>/dev/null)
    printf '%s %s (%s, %s) #%d: kill -9 to exit %.3f s (exit %d): %s\n' "$comp" "$(host_of "$comp")" "$DDS" "$MODE" "$r" "$dt" "$rc" "$cause"
  done
done
echo "kill -9 to exit across namespaces ($DDS, $MODE), s: min / median / max over $REPEATS"
for comp in plant sensors controller maneuver actuators; do
  # shellcheck disable=SC2086
  sorted=$(printf '%s\n' ${times[$comp]:-} | sort -g)
  n=$(grep -c . <<<"$sorted")
  ((n > 0)) || { echo "  $comp: no measurement"; continue; }
  printf '  %-10s %.2f / %.2f / %.2f  (n %d)\n' "$comp" "$(head -1 <<<"$sorted")" \
    "$(sed -n "$(((n + 1) / 2))p" <<<"$sorted")" "$(tail -1 <<<"$sorted")" "$n"
done
