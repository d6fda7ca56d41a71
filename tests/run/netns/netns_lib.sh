# Shared by the network-namespace tests (sourced). The caller defines log, skip and netns
# (bash scripts/netns.sh "$@") before calling these.

# Skips (exit 77 through `skip`) unless this machine lets us create network namespaces and
# veth links in them; probes with a namespace named PREFIX_probe, deleted again.
require_netns() {
  local prefix="$1" err
  [[ "$(id -u)" -eq 0 ]] || skip "network namespaces need root (running as uid $(id -u))"
  command -v ip >/dev/null 2>&1 || skip "'ip' (iproute2) is not installed"
  if ! err="$(ip netns add "${prefix}_probe" 2>&1)"; then
    skip "'ip netns add' is not permitted here: ${err}"
  fi
  if ! err="$(ip -n "${prefix}_probe" link add p0 type veth peer name p1 2>&1)"; then
    skip "veth links cannot be created in a network namespace here: ${err}"
  fi
  ip netns delete "${prefix}_probe"
}

# Deletes the namespaces TAG<PID>_{a,b,c,br} of earlier runs of a test that were killed before
# their cleanup ran, once the processes such a run left behind have ended on their own (each
# gives up within ~20 s): deleting the links under a live Cyclone participant makes it hang on
# exit. Namespaces of this run ($$) and of runs still going are left alone.
remove_stale_runs() {
  local tag="$1" ns old h busy
  local stale=()
  while read -r ns _; do
    [[ "$ns" =~ ^(${tag}([0-9]+))_(a|b|c|br)$ ]] || continue
    if [[ "${BASH_REMATCH[2]}" == "$$" ]] || kill -0 "${BASH_REMATCH[2]}" 2>/dev/null; then
      continue  # this run's, or its run is still going
    fi
    [[ " ${stale[*]} " == *" ${BASH_REMATCH[1]} "* ]] || stale+=("${BASH_REMATCH[1]}")
  done < <(ip netns list 2>/dev/null)
  for old in "${stale[@]}"; do
    busy=""
    for h in a b c; do
      [[ -z "$(ip netns pids "${old}_${h}" 2>/dev/null)" ]] || busy=1
    done
    if [[ -n "$busy" ]]; then
      log "namespaces of an earlier killed run ($old) still hold processes; left for a later run"
    else
      netns down "$old" || true
    fi
  done
}
