#!/usr/bin/env bash
# Another process on this host holds every DDS participant index of a domain: it binds the
# unicast ports of all 61 (7400 + 250 d + 10 + 2 i and the next, i = 0..60; Cyclone DDS takes
# the first free index, and fails when none is: "Failed to find a free participant index"),
# which any local user may do without DDS at all. `scole run` must pick another domain on its
# own (exit 0), and refuse `--domain` of the held domain before it starts anything (exit 2,
# naming the domain).
# Usage: participant_index_test.sh SCOLE SCENARIO
# Run it in a network namespace of its own (unshare -Urn): the ports it holds are its own.
set -euo pipefail
exe=$1 scenario=$2
source "$(dirname "$0")/outsider_env.sh"
python3 - "$out/held" <<'PY' &
import socket, sys, time
held = []
for d in (100,):
    for i in range(61):
        for port in (7400 + 250 * d + 10 + 2 * i, 7400 + 250 * d + 11 + 2 * i):
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            s.bind(("0.0.0.0", port))
            held.append(s)
open(sys.argv[1], "w").write(f"{len(held)}\n")
time.sleep(120)
PY
pids+=($!)
await_file "$out/held" 10 || { echo "FAIL: the ports were not bound"; exit 1; }
echo "ports held: $(cat "$out/held")"
fails=0
rc=0
"$exe" run "$scenario" --steps 50 --no-dofs --no-plots --out "$out/auto" >"$out/auto.log" 2>&1 || rc=$?
domain=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['dds_domain'])" "$out/auto/summary.json" 2>/dev/null || echo none)
echo "scole run (domain left to it): exit $rc, DDS domain $domain"
[ "$rc" = 0 ] || { echo "FAIL: exit $rc"; tail -5 "$out/auto.log"; fails=$((fails + 1)); }
[ "$domain" = 101 ] || { echo "FAIL: ran on domain $domain, expected 101 (the first free)"; fails=$((fails + 1)); }
rc=0
"$exe" run "$scenario" --steps 50 --domain 100 --no-dofs --no-plots --out "$out/held100" >"$out/held100.log" 2>&1 || rc=$?
echo "scole run --domain 100: exit $rc: $(head -1 "$out/held100.log")"
[ "$rc" = 2 ] || { echo "FAIL: exit $rc, expected 2"; fails=$((fails + 1)); }
grep -q -- "--domain 100: 0 of the 61 DDS participant indices of this host are free on it" "$out/held100.log" ||
  { echo "FAIL: the refusal does not say why"; fails=$((fails + 1)); }
[ ! -e "$out/held100/record.csv" ] || { echo "FAIL: the refused run started"; fails=$((fails + 1)); }
[ "$fails" = 0 ] && echo PASS || { echo "FAIL: $fails"; exit 1; }
