#!/usr/bin/env bash
# DDS between "hosts" (network namespaces, scripts/netns.sh) with the unicast configs that
# `netns.sh config` writes from config/*-unicast-peers.xml.in: a dds_probe_peer writer in
# PREFIX_a and a dds_probe_peer reader in PREFIX_b, for Cyclone -> Cyclone, Fast DDS -> Fast DDS,
# Cyclone -> Fast DDS and Fast DDS -> Cyclone. As in dds_probe_multiprocess_test, this script
# holds no DDS entity: it relays the handshake (reader READY, writer MATCHED, then GO to the
# writer), requires "OK 100" from both (the reader checked every sample bit-exact and in order,
# the writer saw every sample acknowledged), lets the reader go (DONE) and requires exit 0 from
# both. While both are matched, it also requires that neither host joined a multicast group.
#
#   netns_probe_test.sh DDS_PROBE_PEER SOURCE_DIR
#
# Exit 0: passed; 1: failed; 77: skipped (not root, or network namespaces / veth links not
# permitted here). Every process it starts is killed by PID and the namespaces are deleted on
# exit, whatever the outcome. The namespaces are named scnp<PID>_{a,b,c,br}; ones left by a run
# that was killed outright (SIGKILL) are deleted by a later run once their processes are gone.
# Domains 228 and 229.
set -euo pipefail
shopt -u patsub_replacement 2>/dev/null || true

readonly SKIP=77
[[ $# -eq 2 ]] || {
  echo "usage: $0 DDS_PROBE_PEER SOURCE_DIR" >&2
  exit 2
}
PEER="$1"
NETNS="$2/scripts/netns.sh"
readonly PEER NETNS
# shellcheck source=netns_lib.sh
source "$(dirname "$0")/netns_lib.sh"
readonly STEP_TIMEOUT=25  # seconds; each dds_probe_peer gives up after 20 s itself
readonly COUNT=100 VALUES=600

prefix="scnp$$"
work=""
pids=()

log() { echo "netns_probe_test: $*"; }
netns() { bash "$NETNS" "$@"; }
fail() {
  log "FAIL: $*"
  exit 1
}
skip() {
  log "SKIPPED: $*"
  exit "$SKIP"
}

cleanup() {
  local rc=$? pid
  trap - EXIT
  for pid in "${pids[@]}"; do
    kill -KILL "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
  if [[ -n "$work" ]]; then
    if ((rc != 0 && rc != SKIP)); then
      local f
      for f in "$work"/*.err; do
        [[ -s "$f" ]] || continue
        log "stderr of $(basename "$f" .err) (last 20 lines):"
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

[[ -x "$PEER" ]] || fail "dds_probe_peer not found or not executable: $PEER"
[[ -r "$NETNS" ]] || fail "netns.sh not found: $NETNS"

# --- may this machine create network namespaces? ----------------------------------------------
require_netns "$prefix"
remove_stale_runs scnp

work="$(mktemp -d "${TMPDIR:-/tmp}/scole_netns_probe.XXXXXX")"
netns up "$prefix"
netns config "$prefix" "$work/cfg"

# dds_probe_peer chooses its profile with --dds-profile where it has the option; otherwise it
# applies profile "loopback" of SCOLE_CONFIG_DIR, so each host gets a directory in which the
# "loopback" names point at that host's unicast files.
if "$PEER" --help 2>/dev/null | grep -q -- '--dds-profile'; then
  profile_args=(--dds-profile unicast)
  config_dir() { echo "$work/cfg/$1"; }
else
  profile_args=()
  for h in a b; do
    mkdir -p "$work/as_loopback/$h"
    ln -s "$work/cfg/$h/cyclonedds-unicast.xml" "$work/as_loopback/$h/cyclonedds-loopback.xml"
    ln -s "$work/cfg/$h/fastdds-unicast.xml" "$work/as_loopback/$h/fastdds-loopback.xml"
  done
  config_dir() { echo "$work/as_loopback/$1"; }
fi

now_ms() { echo $((${EPOCHREALTIME/./} / 1000)); }

# start NAME HOST ARGS...: starts dds_probe_peer in namespace PREFIX_HOST with its stdin and
# stdout on FIFOs; sets NAME_pid and the fd variables NAME_in / NAME_out.
start() {
  local name="$1" host="$2" base pid
  shift 2
  base="$work/${case_name}.${name}"
  mkfifo "$base.in" "$base.out"
  # The subshell closes every descriptor but 0-2 (the other peer's FIFOs, the caller's pipes),
  # then it, ip netns exec and env exec in turn, so $! is dds_probe_peer's PID.
  (
    for fd in /proc/"$BASHPID"/fd/*; do
      fd="${fd##*/}"
      ((fd <= 2)) || eval "exec ${fd}>&-" 2>/dev/null || true
    done
    exec ip netns exec "${prefix}_${host}" env SCOLE_CONFIG_DIR="$(config_dir "$host")" \
      "$PEER" "$@" "${profile_args[@]}"
  ) <"$base.in" >"$base.out" 2>"$base.err" &
  pid=$!
  pids+=("$pid")
  printf -v "${name}_pid" '%s' "$pid"
  # Same order as the child's redirections (stdin, then stdout): neither open blocks for good.
  eval "exec {${name}_in}>\"\$base.in\""
  eval "exec {${name}_out}<\"\$base.out\""
  rm -f "$base.in" "$base.out"
}

# expect NAME LINE: the next line NAME prints must be LINE, within STEP_TIMEOUT.
expect() {
  local name="$1" want="$2" fd line st=0
  fd="${name}_out"
  IFS= read -r -t "$STEP_TIMEOUT" -u "${!fd}" line || st=$?
  if ((st > 128)); then
    fail "$name: expected '$want', got nothing within ${STEP_TIMEOUT} s"
  elif ((st != 0)); then
    fail "$name: expected '$want', got end of output${line:+ (after a partial line: $line)}"
  fi
  [[ "$line" == "$want" ]] || fail "$name: expected '$want', got '$line'"
}

send() {
  local fd="${1}_in"
  echo "$2" >&"${!fd}"
}

# finish NAME: NAME must close its output (exit) within STEP_TIMEOUT and exit with 0.
finish() {
  local name="$1" fd pidvar pid line st=0 rc=0 p kept=()
  fd="${name}_out"
  pidvar="${name}_pid"
  pid="${!pidvar}"
  IFS= read -r -t "$STEP_TIMEOUT" -u "${!fd}" line || st=$?
  if ((st == 0)); then
    fail "$name: unexpected output '$line'"
  elif ((st > 128)); then
    fail "$name: still running ${STEP_TIMEOUT} s after its last step"
  fi
  wait "$pid" || rc=$?
  # Reaped: its PID may be reused from now on, so the cleanup must not kill it any more.
  for p in "${pids[@]}"; do [[ "$p" == "$pid" ]] || kept+=("$p"); done
  pids=("${kept[@]}")
  ((rc == 0)) || fail "$name: exit code $rc"
  eval "exec {${name}_in}>&- {${name}_out}<&-"
}

# No DDS multicast group may be joined in a host namespace (224.0.0.1 is the kernel's own).
no_multicast_joined() {
  local ns="$1" groups
  groups="$(ip -n "$ns" -4 maddr show 2>/dev/null | awk '$1 == "inet" && $2 != "224.0.0.1" {print $2}')"
  [[ -z "$groups" ]] || fail "$ns joined multicast group(s) $(tr '\n' ' ' <<<"$groups")"
}

results=()
case_name=""

# run_case WRITER_VENDOR READER_VENDOR DOMAIN
run_case() {
  local wv="$1" rv="$2" domain="$3" name t0 t_match t_data t_ack
  name="${wv}_to_${rv}"
  case_name="$name"
  local common=(--domain "$domain" --topic "scole_test_probe_netns_${name}_$$"
    --run-id "run_netns_${name}_$$" --count "$COUNT" --values "$VALUES")
  log "$name: writer ($wv) in ${prefix}_a $(netns addr "$prefix" a), reader ($rv) in ${prefix}_b $(netns addr "$prefix" b), domain $domain"

  t0="$(now_ms)"
  start reader b --role read --vendor "$rv" "${common[@]}"
  start writer a --role write --vendor "$wv" "${common[@]}"
  expect reader READY
  expect writer MATCHED
  t_match="$(now_ms)"
  no_multicast_joined "${prefix}_a"
  no_multicast_joined "${prefix}_b"

  send writer GO
  expect reader "OK $COUNT"
  t_data="$(now_ms)"
  expect writer "OK $COUNT"
  t_ack="$(now_ms)"
  send reader DONE
  finish writer
  finish reader

  results+=("$(printf '%-19s start + discovery %5d ms, %d x %d doubles received in %4d ms, acknowledged in %4d ms' \
    "$name:" $((t_match - t0)) "$COUNT" "$VALUES" $((t_data - t_match)) $((t_ack - t_match)))")
  log "${results[-1]}"
}

run_case cyclone cyclone 228
run_case fastdds fastdds 229
run_case cyclone fastdds 228
run_case fastdds cyclone 229

log "every sample arrived bit-exact and in order, no multicast, in all ${#results[@]} pairings:"
printf '  %s\n' "${results[@]}"
