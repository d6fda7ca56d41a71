#!/usr/bin/env bash
# Three "hosts" on one machine, as Linux network namespaces, for runs and tests over DDS
# unicast between hosts. Needs root (or CAP_SYS_ADMIN + CAP_NET_ADMIN) and iproute2.
#
#   netns.sh up PREFIX          create PREFIX_a, PREFIX_b, PREFIX_c (the hosts) and PREFIX_br
#                               (a bridge joining them); check they reach each other
#   netns.sh down PREFIX        delete all four (idempotent: succeeds when nothing is there);
#                               end the processes running in them first
#   netns.sh config PREFIX DIR  write DIR/a, DIR/b, DIR/c, each with cyclonedds-unicast.xml and
#                               fastdds-unicast.xml filled from config/*-unicast-peers.xml.in
#   netns.sh check PREFIX       check that each host reaches the other two (ping if installed,
#                               otherwise an ARP exchange)
#   netns.sh addr PREFIX HOST   print the address of host a, b or c (its live one when up)
#
# Layout (nothing is created in the calling namespace; all links are made inside the new ones):
#   PREFIX_a  scole0 10.77.0.1/24 --veth-- va ┐
#   PREFIX_b  scole0 10.77.0.2/24 --veth-- vb ├ br0 (bridge) in PREFIX_br
#   PREFIX_c  scole0 10.77.0.3/24 --veth-- vc ┘
# lo is up in every namespace; multicast is off on every link and IPv6 is off on scole0, so DDS
# traffic between hosts can only be IPv4 unicast. No route leaves 10.77.0.0/24.
# SCOLE_NETNS_SUBNET (default 77) sets the third octet: 10.<n>.0.x. Each PREFIX has its own
# bridge namespace, so two sets never see each other's traffic whatever their subnets; use
# distinct prefixes for concurrent sets (and the same SCOLE_NETNS_SUBNET for up and config).
#
# Running a process on a host:
#   ip netns exec PREFIX_a env SCOLE_CONFIG_DIR=DIR/a <exe> ... --dds-profile unicast
set -euo pipefail
shopt -u patsub_replacement 2>/dev/null || true  # bash 5.2: '&' in ${x//p/r} stays literal

readonly HOSTS=(a b c)
readonly HOST_IF=scole0  # the interface of each host namespace
readonly BRIDGE=br0      # the bridge in PREFIX_br
SCRIPT_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
readonly SCRIPT_DIR
readonly TEMPLATE_DIR="${SCRIPT_DIR}/../config"

die() {
  echo "netns.sh: error: $*" >&2
  exit 1
}

show_help() {
  sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "${BASH_SOURCE[0]}"
  exit 0
}

usage() {
  echo "usage:" >&2
  sed -n 's/^#   \(netns\.sh [a-z]* [A-Z][A-Z ]*[A-Z]\)  .*$/  \1/p' "${BASH_SOURCE[0]}" >&2
  echo "  netns.sh help               what each does" >&2
  exit 2
}

check_prefix() {
  local prefix="$1"
  [[ "$prefix" =~ ^[A-Za-z0-9][A-Za-z0-9_-]{0,31}$ ]] ||
    die "PREFIX '$prefix' must be 1-32 characters of letters, digits, '_' or '-', starting with a letter or digit"
}

subnet_octet() {
  local n="${SCOLE_NETNS_SUBNET:-77}"
  if ! [[ "$n" =~ ^[0-9]{1,3}$ ]] || ((10#$n > 255)); then
    die "SCOLE_NETNS_SUBNET='$n' must be an integer 0..255 (the third octet of 10.x.0.0/24)"
  fi
  echo $((10#$n))
}

host_index() {
  case "$1" in
    a) echo 1 ;;
    b) echo 2 ;;
    c) echo 3 ;;
    *) die "host '$1' must be a, b or c" ;;
  esac
}

host_addr() { echo "10.$(subnet_octet).0.$(host_index "$1")"; }

# The address host $2 of set $1 has if it is up, else the one it gets from `up`.
live_addr() {
  local ns="${1}_${2}" actual
  host_index "$2" >/dev/null
  if ns_exists "$ns"; then
    actual="$(ip -n "$ns" -4 -o addr show dev "$HOST_IF" 2>/dev/null | awk '{print $4}' | cut -d/ -f1)"
    [[ -n "$actual" ]] || die "$ns has no IPv4 address on $HOST_IF"
    echo "$actual"
  else
    host_addr "$2"
  fi
}

ns_exists() { [[ -e "/var/run/netns/$1" ]] || ip netns list 2>/dev/null | grep -qE "^$1( |$)"; }

need_ip() {
  command -v ip >/dev/null 2>&1 || die "'ip' not found (install iproute2)"
}

need_root() {
  [[ "$(id -u)" -eq 0 ]] || die "network namespaces need root (run as root or with sudo)"
}

# --- down -------------------------------------------------------------------------------------

cmd_down() {
  local prefix="$1" ns pids
  command -v ip >/dev/null 2>&1 || return 0  # without iproute2 there is nothing of ours to delete
  for ns in "${prefix}_a" "${prefix}_b" "${prefix}_c" "${prefix}_br"; do
    ns_exists "$ns" || continue
    pids="$(ip netns pids "$ns" 2>/dev/null | tr '\n' ' ' || true)"
    if [[ -n "${pids// /}" ]]; then
      echo "netns.sh: warning: processes still in $ns (PIDs ${pids% }) lose their network (a Cyclone DDS participant then hangs on exit: end them first)" >&2
    fi
    if ! ip netns delete "$ns" 2>/dev/null && ns_exists "$ns"; then
      echo "netns.sh: warning: could not delete namespace $ns" >&2
    fi
  done
  return 0
}

# --- up ---------------------------------------------------------------------------------------

run() {
  # One setup step; a failure names it.
  "$@" || die "step failed: $*"
}

undo_up() {
  local rc=$?
  ((rc == 0)) || cmd_down "$UP_PREFIX"
}

cmd_up() {
  local prefix="$1" h ns addr octet br
  br="${prefix}_br"
  need_root
  need_ip
  octet="$(subnet_octet)"
  for ns in "${prefix}_a" "${prefix}_b" "${prefix}_c" "$br"; do
    ! ns_exists "$ns" || die "namespace $ns already exists (run: $0 down $prefix)"
  done
  # A failure half-way leaves nothing behind.
  UP_PREFIX="$prefix"
  trap undo_up EXIT

  run ip netns add "$br"
  run ip -n "$br" link set lo up
  run ip -n "$br" link add "$BRIDGE" type bridge forward_delay 0 stp_state 0 mcast_snooping 0
  run ip -n "$br" link set "$BRIDGE" multicast off
  run ip -n "$br" link set "$BRIDGE" up
  for h in "${HOSTS[@]}"; do
    ns="${prefix}_${h}"
    addr="10.${octet}.0.$(host_index "$h")"
    run ip netns add "$ns"
    run ip -n "$ns" link set lo up
    # Both ends are created inside the bridge namespace and one is moved to the host at once.
    run ip -n "$br" link add "v${h}" type veth peer name "$HOST_IF" netns "$ns"
    run ip -n "$br" link set "v${h}" master "$BRIDGE"
    run ip -n "$br" link set "v${h}" multicast off
    run ip -n "$br" link set "v${h}" up
    if [[ -w "/proc/sys/net/ipv6/conf/all/disable_ipv6" ]]; then
      ip netns exec "$ns" sh -c "echo 1 > /proc/sys/net/ipv6/conf/${HOST_IF}/disable_ipv6" 2>/dev/null || true
    fi
    run ip -n "$ns" link set "$HOST_IF" multicast off
    run ip -n "$ns" addr add "${addr}/24" dev "$HOST_IF"
    run ip -n "$ns" link set "$HOST_IF" up
  done
  cmd_check "$prefix"
  trap - EXIT
  echo "netns.sh: up: ${prefix}_a 10.${octet}.0.1, ${prefix}_b 10.${octet}.0.2, ${prefix}_c 10.${octet}.0.3 (interface ${HOST_IF}), bridge in ${br}"
}

# --- check ------------------------------------------------------------------------------------

# Whether host namespace $1 reaches address $2: ping if present, else an ARP exchange started by
# one UDP datagram (the neighbour entry turns REACHABLE only when the peer answered).
reaches() {
  local ns="$1" addr="$2" i state
  if command -v ping >/dev/null 2>&1; then
    ip netns exec "$ns" ping -c 1 -W 2 -q "$addr" >/dev/null 2>&1
    return
  fi
  ip -n "$ns" neigh flush to "$addr" dev "$HOST_IF" 2>/dev/null || true
  ip netns exec "$ns" bash -c "echo x > /dev/udp/${addr}/9" 2>/dev/null || true
  for ((i = 0; i < 200; i++)); do
    state="$(ip -n "$ns" neigh show to "$addr" dev "$HOST_IF" 2>/dev/null)"
    case "$state" in
      *REACHABLE* | *STALE* | *DELAY* | *PROBE*) [[ "$state" == *lladdr* ]] && return 0 ;;
      *FAILED* | *INCOMPLETE*) ;;
    esac
    sleep 0.01  # poll interval of a bounded wait (at most ~2 s) on the neighbour table
  done
  return 1
}

cmd_check() {
  local prefix="$1" h p failed=0
  need_ip
  for h in "${HOSTS[@]}"; do
    ns_exists "${prefix}_${h}" || die "namespace ${prefix}_${h} does not exist (run: $0 up $prefix)"
  done
  for h in "${HOSTS[@]}"; do
    for p in "${HOSTS[@]}"; do
      [[ "$h" != "$p" ]] || continue
      if ! reaches "${prefix}_${h}" "$(live_addr "$prefix" "$p")"; then
        echo "netns.sh: ${prefix}_${h} does not reach ${p} at $(live_addr "$prefix" "$p")" >&2
        failed=1
      fi
    done
  done
  ((failed == 0)) || die "hosts of $prefix do not reach each other"
}

# --- config -----------------------------------------------------------------------------------

read_template() {
  local file="${TEMPLATE_DIR}/$1"
  [[ -r "$file" ]] || die "template $file not found"
  cat "$file"
}

# Replaces placeholder $2 by $3 in text $1; fails naming the template if $2 is not in it.
fill() {
  local text="$1" key="$2" value="$3" template="$4"
  [[ "$text" == *"$key"* ]] || die "placeholder $key not found in $template"
  printf '%s' "${text//"$key"/$value}"
}

# header TEMPLATE HOST WHAT: the comment that replaces the template's own in a filled file.
header() {
  cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!--
  Written by scripts/netns.sh config from config/$1,
  for host $2 ($3) of three network-namespace hosts:
  unicast to $(host_addr a), $(host_addr b) and $(host_addr c), no multicast.
  Use with SCOLE_CONFIG_DIR=<this directory> and the DDS profile "unicast"; the template says
  what each setting is for.
-->
EOF
}

# body TEXT TEMPLATE: the template after its leading comment (the XML declaration and the
# comment describe the placeholders, so they are not filled but replaced by header()).
body() {
  local text="$1" template="$2"
  [[ "$text" == *"-->"* ]] || die "$template has no leading comment"
  text="${text#*-->}"
  printf '%s' "${text#$'\n'}"
}

cmd_config() {
  local prefix="$1" dir="$2" h p ns addr actual cyclone fastdds cy_peers fd_peers out text
  local -r cy_t=cyclonedds-unicast-peers.xml.in fd_t=fastdds-unicast-peers.xml.in
  cyclone="$(read_template "$cy_t")"
  cyclone="$(body "$cyclone" "$cy_t")"
  fastdds="$(read_template "$fd_t")"
  fastdds="$(body "$fastdds" "$fd_t")"

  # One peer per host, this one included; the list is the same for every host. Indented like
  # the placeholder's line in each template.
  cy_peers="" fd_peers=""
  for p in "${HOSTS[@]}"; do
    [[ -z "$cy_peers" ]] || cy_peers+=$'\n        '
    [[ -z "$fd_peers" ]] || fd_peers+=$'\n            '
    cy_peers+="<Peer address=\"$(host_addr "$p")\"/>"
    fd_peers+="<locator><udpv4><address>$(host_addr "$p")</address></udpv4></locator>"
  done

  for h in "${HOSTS[@]}"; do
    ns="${prefix}_${h}"
    addr="$(host_addr "$h")"
    # When the host is up, its address must be the one written (same SCOLE_NETNS_SUBNET).
    if ns_exists "$ns"; then
      actual="$(live_addr "$prefix" "$h")"
      [[ "$actual" == "$addr" ]] ||
        die "$ns has address '${actual}' on ${HOST_IF}, not $addr (was it brought up with another SCOLE_NETNS_SUBNET?)"
    fi
    out="${dir}/${h}"
    mkdir -p "$out" || die "cannot create $out"

    text="$(fill "$cyclone" @SCOLE_DDS_INTERFACE@ "$HOST_IF" "$cy_t")"
    text="$(fill "$text" @SCOLE_DDS_PEERS@ "$cy_peers" "$cy_t")"
    { header "$cy_t" "$h" "$addr, interface $HOST_IF" && printf '%s\n' "$text"; } \
      >"${out}/cyclonedds-unicast.xml" || die "cannot write ${out}/cyclonedds-unicast.xml"
    text="$(fill "$fastdds" @SCOLE_DDS_ADDRESS@ "$addr" "$fd_t")"
    text="$(fill "$text" @SCOLE_FASTDDS_PEERS@ "$fd_peers" "$fd_t")"
    { header "$fd_t" "$h" "$addr" && printf '%s\n' "$text"; } \
      >"${out}/fastdds-unicast.xml" || die "cannot write ${out}/fastdds-unicast.xml"

    ! grep -q '@SCOLE_' "${out}/cyclonedds-unicast.xml" "${out}/fastdds-unicast.xml" ||
      die "a placeholder was left unfilled in ${out} (the templates have one this script does not know)"
  done
  echo "netns.sh: config: ${dir}/{a,b,c}/{cyclonedds,fastdds}-unicast.xml (hosts $(host_addr a), $(host_addr b), $(host_addr c))"
}

# --- main -------------------------------------------------------------------------------------

[[ $# -ge 1 ]] || usage
cmd="$1"
shift
case "$cmd" in
  up | down | check)
    [[ $# -eq 1 ]] || usage
    check_prefix "$1"
    "cmd_$cmd" "$1"
    ;;
  config)
    [[ $# -eq 2 ]] || usage
    check_prefix "$1"
    [[ -n "$2" ]] || die "DIR must not be empty"
    cmd_config "$1" "$2"
    ;;
  addr)
    [[ $# -eq 2 ]] || usage
    check_prefix "$1"
    live_addr "$1" "$2"
    ;;
  -h | --help | help) show_help ;;
  *)
    echo "netns.sh: unknown command '$cmd'" >&2
    usage
    ;;
esac
