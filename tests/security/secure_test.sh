#!/usr/bin/env bash
# A shipped scenario run with DDS Security (--secure) over one vendor; the digest must be the
# pinned one (the unsecured runs').
#   digest:   the secured run alone; its secure/ files are mode 0600;
#   outsider: an unauthenticated outsider (no certificates) writes a Command and an
#             ActuatorForce for every step (--blind) and reads every data topic: it must read
#             nothing, match no reader, and no node may see one of its samples (rejected 0);
#   denied:   an outsider under the controller's own identity writes ActuatorForce, which the
#             controller's permissions do not grant: the writer must be refused (its creation
#             fails), and its Commands (granted) reach the actuators and are refused by the
#             binding of inputs, counted against its participant in summary.json refused_by.
# Usage: secure_test.sh SCOLE OUTSIDER SCENARIO_DIR NAME VENDOR CASE DIGESTS
# Run it in a network namespace of its own (unshare -Urn): its DDS traffic must reach nobody.
set -euo pipefail
exe=$1 outsider=$2 dir=$3 name=$4 vendor=$5 case=$6 pinned=$7
want=$(awk -v n="$name" '$1 == n { print $2 }' "$pinned")
[ -n "$want" ] || { echo "FAIL: $name has no pinned digest in $pinned"; exit 1; }
out=$(mktemp -d)
opid=
cleanup() {
  if [ -n "$opid" ]; then kill -KILL "$opid" 2>/dev/null || true; fi
  rm -rf "$out"
}
trap cleanup EXIT
export SCOLE_RUN_REGISTRY="$out/registry"
run_id="secure-$case-$vendor-$$"
case $case in
  digest) ;;
  outsider) "$outsider" --run "$run_id" --blind --timeout-s 150 >"$out/outsider.json" 2>"$out/outsider.log" &
            opid=$! ;;
  denied) "$outsider" --run "$run_id" --blind --identity-of controller --timeout-s 150 \
            >"$out/outsider.json" 2>"$out/outsider.log" &
          opid=$! ;;
  *) echo "unknown case $case"; exit 2 ;;
esac
pace=()
# With an outsider: paced at twice real time (5 s for the 1000 steps; the digest is the same
# paced or not), so that it has joined and written well before the run ends.
if [ -n "$opid" ]; then pace=(--realtime 2); fi
rc=0
"$exe" run "$dir/$name.toml" --dds "$vendor" --secure --run-id "$run_id" --no-dofs --no-plots \
  "${pace[@]}" --out "$out/run" >"$out/log" 2>&1 || rc=$?
if [ -n "$opid" ]; then
  wait "$opid" 2>/dev/null || true
  opid=
  cat "$out/outsider.json" "$out/outsider.log" || true
fi
if [ "$rc" != 0 ]; then
  echo "FAIL: the secured run ($case) exited $rc"
  tail -20 "$out/log"
  exit 1
fi
python3 - "$out/run" "$want" "$case" "$out/outsider.json" <<'PY'
import json, os, stat, sys
run, want, case = sys.argv[1], sys.argv[2], sys.argv[3]
s = json.load(open(os.path.join(run, "summary.json")))
print(f"digest {s['digest']}; secure {s.get('secure')}; rejected {s['rejected']}; "
      f"refused_by {s.get('refused_by')}; failure {s.get('failure')}; wall {s.get('wall_s')}")
ok = s["digest"] == want and s.get("failure") is None and s.get("secure") == "sign"
if not ok:
    print(f"FAIL: pinned digest {want}, secure 'sign', no failure expected")
    sys.exit(1)
# Every key and certificate: a regular file of mode 0600.
files = 0
for root, dirs, names in os.walk(os.path.join(run, "secure")):
    for n in names:
        m = stat.S_IMODE(os.stat(os.path.join(root, n)).st_mode)
        files += 1
        if m != 0o600:
            print(f"FAIL: {root}/{n} has mode {m:o}, expected 600")
            sys.exit(1)
if files < 6 * 7:
    print(f"FAIL: {files} files in secure/, expected 6 for each of at least 7 participants")
    sys.exit(1)
if case != "digest":
    # Fast DDS logs its errors on stdout too: the JSON lines are the outsider's.
    o = [json.loads(l) for l in open(sys.argv[4]) if l.startswith("{")][-1]
    print(f"outsider: {o}")
    if case == "outsider":
        ok = (not o["authenticated"] and o["seen"] == 0 and o["forged"] > 0 and
              all(v == 0 for v in o["matched_max"].values()) and s["rejected"] == 0 and
              not s.get("refused_by"))
    else:
        # Its Commands reach the actuators (the controller may write Command) and are refused
        # by the binding of inputs (another participant than the controller's), counted by
        # source: refused_by names it, and it alone.
        refused = s.get("refused_by") or {}
        print(f"refused from the outsider's participant: {refused.get(o['participant'], 0)}")
        ok = (o["authenticated"] and "scole/actuator_force" in o["refused_writers"] and
              "scole/command" not in o["refused_writers"] and o["forged"] > 0 and
              o["matched_max"]["command"] > 0 and refused.get(o["participant"], 0) > 0 and
              set(refused) == {o["participant"]} and s["rejected"] >= refused[o["participant"]])
print("PASS" if ok else "FAIL")
sys.exit(0 if ok else 1)
PY
