#!/usr/bin/env bash
# A whole `scole run` over three "hosts" (network namespaces, scripts/netns.sh) with the unicast
# configs of `netns.sh config`: the orchestrator and recorder in PREFIX_c, plant, sensors,
# maneuver and actuators in PREFIX_a and the controllers in PREFIX_b, started by the
# orchestrator through [[launch]] command templates appended to a copy of the scenario. Each
# case must end with exit 0, failure null, the requested steps and the digest of the same
# scenario and steps run in process (no DDS, no namespaces). The templates log the PID and the
# namespace of every component as it starts (the shell they run execs the component, so the
# PID is the one the component reports); each PID in summary.json must have been logged in the
# namespace meant for it, every component must have exited 0, and no process may be left in
# any host once the run is over. While the run goes on, no host may join a multicast group.
#
#   netns_run_test.sh SCOLE SOURCE_DIR
#
# Cases: fig6_roll30_udc10 and fig6_roll30_udc10_pernode (ten controller processes), each with
# --dds cyclone and --dds mixed (orchestrator, plant, sensors on Cyclone; controllers,
# maneuver, actuators on Fast DDS), 300 steps each.
#
# Exit 0: passed; 1: failed; 77: skipped (not root, or network namespaces / veth links not
# permitted here). The scole run it starts is ended by PID (SIGTERM: the orchestrator ends its
# own children; then SIGKILL), any component of this run still in a host is killed by its
# logged PID, and the namespaces are deleted on exit, whatever the outcome. The namespaces are
# named scnr<PID>_{a,b,c,br}; ones left by a run that was killed outright (SIGKILL) are
# deleted by a later run once their processes are gone. Domains 228 and 229.
set -euo pipefail
shopt -u patsub_replacement 2>/dev/null || true

readonly SKIP=77
[[ $# -eq 2 ]] || {
  echo "usage: $0 SCOLE SOURCE_DIR" >&2
  exit 2
}
SCOLE="$1"
SOURCE_DIR="$2"
NETNS="$2/scripts/netns.sh"
readonly SCOLE SOURCE_DIR NETNS
# shellcheck source=netns_lib.sh
source "$(dirname "$0")/netns_lib.sh"
readonly STEPS=300
readonly CASE_TIMEOUT=60  # seconds; the orchestrator gives up on startup after 30 s itself
readonly TERM_GRACE=10    # seconds between SIGTERM and SIGKILL for the scole run

prefix="scnr$$"
work=""
run_pid=""
case_name=""

log() { echo "netns_run_test: $*"; }
netns() { bash "$NETNS" "$@"; }
fail() {
  log "FAIL${case_name:+ ($case_name)}: $*"
  exit 1
}
skip() {
  log "SKIPPED: $*"
  exit "$SKIP"
}

# Components of this run that are still alive in one of this run's hosts, by logged PID.
kill_logged_components() {
  local name pid ns f
  [[ -n "$work" ]] || return 0
  for f in "$work"/*.hosts.log; do
    [[ -r "$f" ]] || continue
    while read -r name pid ns; do
      [[ "$pid" =~ ^[0-9]+$ && "$ns" == "${prefix}_"* ]] || continue
      # Only if the PID is still that process: in the namespace it was logged in.
      [[ "$(ip netns identify "$pid" 2>/dev/null)" == "$ns" ]] || continue
      log "killing $name (PID $pid) left in $ns"
      kill -KILL "$pid" 2>/dev/null || true
    done <"$f"
  done
}

# stop_run: ends the scole run by PID (SIGTERM, then SIGKILL after TERM_GRACE s) and reaps it.
stop_run() {
  local i
  [[ -n "$run_pid" ]] || return 0
  if kill -0 "$run_pid" 2>/dev/null; then
    kill -TERM "$run_pid" 2>/dev/null || true
    for ((i = 0; i < TERM_GRACE * 10; i++)); do
      kill -0 "$run_pid" 2>/dev/null || break
      sleep 0.1  # poll interval of a bounded wait for the orchestrator to end its children
    done
    kill -KILL "$run_pid" 2>/dev/null || true
  fi
  wait "$run_pid" 2>/dev/null || true
  run_pid=""
}

cleanup() {
  local rc=$? f
  trap - EXIT
  ((rc <= 128)) || log "interrupted (exit $rc)${case_name:+ during $case_name}"
  stop_run
  kill_logged_components
  if [[ -n "$work" ]]; then
    if ((rc != 0 && rc != SKIP)); then
      for f in "$work"/*.err "$work"/*.hosts.log; do
        [[ -s "$f" ]] || continue
        log "$(basename "$f") (last 20 lines):"
        sed 's/^/  /' "$f" | tail -n 20
      done
    fi
    rm -rf "$work"
  fi
  ip netns delete "${prefix}_probe" 2>/dev/null || true
  [[ ! -r "$NETNS" ]] || netns down "$prefix" || true
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 129' HUP
trap 'exit 130' INT
trap 'exit 143' TERM

[[ -x "$SCOLE" ]] || fail "scole not found or not executable: $SCOLE"
for c in plant sensors controller maneuver actuators; do
  [[ -x "$(dirname "$SCOLE")/scole-$c" ]] || fail "scole-$c not found next to $SCOLE"
done
[[ -r "$NETNS" ]] || fail "netns.sh not found: $NETNS"

# --- may this machine create network namespaces? ----------------------------------------------
require_netns "$prefix"
remove_stale_runs scnr

work="$(mktemp -d "${TMPDIR:-/tmp}/scole_netns_run.XXXXXX")"
# The directory is written into shell commands inside TOML strings.
[[ "$work" =~ ^[A-Za-z0-9_./-]+$ ]] ||
  fail "work directory '$work' has characters a launch template cannot hold (set TMPDIR)"
netns up "$prefix"
netns config "$prefix" "$work/cfg"

now_ms() { echo $((${EPOCHREALTIME/./} / 1000)); }

# top_value FILE KEY: the value of a top-level scalar of a summary.json (as scole writes it:
# two-space indent, one key a line), quotes and trailing comma removed.
top_value() {
  sed -n "s/^  \"$2\": \"\{0,1\}\([^\",]*\)\"\{0,1\},\{0,1\}\$/\1/p" "$1"
}

# processes FILE: "component pid vendor exit" for each entry of summary.json's processes
# ("-" for an exit the orchestrator does not report, its own).
processes() {
  awk '
    /^  "processes": \[/ { inp = 1; next }
    inp && /^  \]/ { inp = 0 }
    !inp { next }
    { line = $0; gsub(/[",]/, "", line); split(line, f, /[: ]+/) }
    /^    \{/ { c = ""; p = ""; v = ""; e = "-" }
    /^      "component":/ { c = f[3] }
    /^      "pid":/ { p = f[3] }
    /^      "vendor":/ { v = f[3] }
    /^      "exit":/ { e = f[3] }
    /^    \}/ { print c, p, v, e }
  ' "$1"
}

# No DDS multicast group may be joined in a host namespace (224.0.0.1 is the kernel's own).
no_multicast_joined() {
  local ns="$1" groups
  groups="$(ip -n "$ns" -4 maddr show 2>/dev/null | awk '$1 == "inet" && $2 != "224.0.0.1" {print $2}')"
  [[ -z "$groups" ]] || fail "$ns joined multicast group(s) $(tr '\n' ' ' <<<"$groups")"
}

# launch_table COMPONENTS HOST LOG: a [[launch]] table starting COMPONENTS (TOML array items)
# in PREFIX_HOST with that host's configs; the started shell logs "name PID namespace" to LOG
# and execs the component (through ip netns exec and env, which exec too).
launch_table() {
  local components="$1" host="$2" hosts_log="$3"
  cat <<EOF

[[launch]]
components = [${components}]
command = "ip netns exec ${prefix}_${host} sh -c 'echo {component} \$\$ \$(ip netns identify \$\$) >> ${hosts_log}; exec env SCOLE_CONFIG_DIR=${work}/cfg/${host} \\"\$0\\" \\"\$@\\"' {exe} {args}"
EOF
}

# expected_vendor DDS COMPONENT: the vendor --dds DDS gives COMPONENT (a controller instance
# name for every name but the five fixed ones).
expected_vendor() {
  local dds="$1" c="$2"
  if [[ "$dds" != mixed ]]; then
    echo "$dds"
    return
  fi
  case "$c" in
    orchestrator | plant | sensors) echo cyclone ;;
    *) echo fastdds ;;
  esac
}

results=()

# run_case SCENARIO DDS DOMAIN
run_case() {
  local scen_name="$1" dds="$2" domain="$3"
  local scen="$SOURCE_DIR/scenarios/${scen_name}.toml"
  case_name="${scen_name}/${dds}"
  local base="$work/${scen_name}.${dds}"
  local hosts_log="${base}.hosts.log" run_scen="${base}.toml" out="${base}.out.d"
  local ref_digest digest failure steps rc=0 t0 t1 i h line
  [[ -r "$scen" ]] || fail "scenario $scen not found"

  # The reference: the same scenario and steps in process, on this (the calling) namespace.
  "$SCOLE" run "$scen" --inprocess --steps "$STEPS" --out "${base}.ref.d" --no-plots \
    >"${base}.ref.log" 2>"${base}.ref.err" || fail "in-process reference run failed"
  ref_digest="$(top_value "${base}.ref.d/summary.json" digest)"
  [[ "$ref_digest" =~ ^[0-9a-f]{64}$ ]] || fail "no digest in the in-process summary.json"

  {
    cat "$scen"
    launch_table '"plant", "sensors", "maneuver", "actuators"' a "$hosts_log"
    launch_table '"controllers"' b "$hosts_log"
  } >"$run_scen"
  : >"$hosts_log"

  log "$case_name: orchestrator in ${prefix}_c $(netns addr "$prefix" c), plant/sensors/maneuver/actuators in ${prefix}_a $(netns addr "$prefix" a), controllers in ${prefix}_b $(netns addr "$prefix" b), domain $domain, $STEPS steps"
  t0="$(now_ms)"
  # ip netns exec and env exec in turn, so $! is the scole run's PID.
  ip netns exec "${prefix}_c" env SCOLE_CONFIG_DIR="$work/cfg/c" \
    "$SCOLE" run "$run_scen" --dds "$dds" --dds-profile unicast --domain "$domain" \
    --run-id "netns_${scen_name}_${dds}_$$" --out "$out" --no-plots --steps "$STEPS" \
    >"${base}.log" 2>"${base}.err" &
  run_pid=$!
  for ((i = 0; i < CASE_TIMEOUT * 5; i++)); do
    kill -0 "$run_pid" 2>/dev/null || break
    for h in a b c; do no_multicast_joined "${prefix}_${h}"; done
    sleep 0.2  # poll interval of a bounded wait for the run to end
  done
  if kill -0 "$run_pid" 2>/dev/null; then
    fail "scole run still running after ${CASE_TIMEOUT} s"
  fi
  wait "$run_pid" || rc=$?
  run_pid=""
  t1="$(now_ms)"

  [[ -r "$out/summary.json" ]] || fail "scole run exited with $rc and wrote no summary.json"
  failure="$(top_value "$out/summary.json" failure)"
  if [[ "$failure" != null ]]; then
    fail "summary.json failure: $(sed -n '/^  "failure": {/,/^  }/p' "$out/summary.json" | tr -d '\n ' | cut -c 11-)"
  fi
  ((rc == 0)) || fail "scole run exited with $rc"
  steps="$(top_value "$out/summary.json" steps)"
  [[ "$steps" == "$STEPS" ]] || fail "summary.json steps $steps, expected $STEPS"
  digest="$(top_value "$out/summary.json" digest)"
  [[ "$digest" == "$ref_digest" ]] ||
    fail "digest $digest differs from the in-process run's $ref_digest"

  # Where each process ran: the orchestrator is the process started here in PREFIX_c; each
  # component's PID must have been logged by its template in the namespace meant for it.
  local name pid vendor exitc want_ns got_ns n=0 n_ctl=0
  while read -r name pid vendor exitc; do
    [[ "$pid" =~ ^[0-9]+$ ]] || fail "summary.json: no PID for process '$name'"
    [[ "$vendor" == "$(expected_vendor "$dds" "$name")" ]] ||
      fail "$name ran on $vendor, expected $(expected_vendor "$dds" "$name")"
    if [[ "$name" == orchestrator ]]; then
      continue
    fi
    case "$name" in
      plant | sensors | maneuver | actuators) want_ns="${prefix}_a" ;;
      *)
        want_ns="${prefix}_b"
        n_ctl=$((n_ctl + 1))
        ;;
    esac
    [[ "$exitc" == 0 ]] || fail "$name (PID $pid) exit $exitc"
    line="$(awk -v n="$name" -v p="$pid" '$1 == n && $2 == p' "$hosts_log")"
    [[ -n "$line" ]] || fail "$name (PID $pid) was not started by a launch template"
    got_ns="${line##* }"
    [[ "$got_ns" == "$want_ns" ]] || fail "$name (PID $pid) ran in '$got_ns', not $want_ns"
    [[ "$(ip netns identify "$pid" 2>/dev/null)" != "$want_ns" ]] ||
      fail "$name (PID $pid) is still running in $want_ns"
    n=$((n + 1))
  done < <(processes "$out/summary.json")
  ((n >= 5 && n_ctl >= 1)) || fail "summary.json lists $n components ($n_ctl controllers)"
  [[ "$(wc -l <"$hosts_log")" -eq "$n" ]] ||
    fail "the templates started $(wc -l <"$hosts_log") processes, summary.json lists $n"
  for h in a b c; do
    [[ -z "$(ip netns pids "${prefix}_${h}" 2>/dev/null)" ]] ||
      fail "processes left in ${prefix}_${h}: $(ip netns pids "${prefix}_${h}" | tr '\n' ' ')"
  done

  results+=("$(printf '%-36s %2d components in a/b, %5d ms wall (run %s s, lock-step %s s, %.0f steps/s)' \
    "$case_name:" "$n" $((t1 - t0)) "$(top_value "$out/summary.json" wall_s | cut -c 1-5)" \
    "$(top_value "$out/summary.json" lockstep_s | cut -c 1-5)" \
    "$(top_value "$out/summary.json" steps_per_s)")")
  log "${results[-1]}"
  case_name=""
}

run_case fig6_roll30_udc10 cyclone 228
run_case fig6_roll30_udc10_pernode cyclone 229
run_case fig6_roll30_udc10 mixed 228
run_case fig6_roll30_udc10_pernode mixed 229

log "every run across ${prefix}_a/b/c matched its in-process digest, each process ran in its host, no multicast:"
printf '  %s\n' "${results[@]}"
