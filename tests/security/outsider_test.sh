#!/usr/bin/env bash
# A shipped scenario run over one vendor with an outsider on its domain; the digest must be
# the pinned one.
#   forge: scole-outsider --forge writes altered copies of every Command and ActuatorForce
#          (right run id, step, lengths, finite values); they must be refused and counted;
#   stop:  an outside RELIABLE reader stops itself (SIGSTOP) mid-run;
#   kill:  an outside RELIABLE reader kills itself (SIGKILL) mid-run;
#   early: scole-outsider --early is on the run's domain (DDS domain 85) before the run
#          starts, with a writer and a reader of every data topic and a durable design
#          model forged for the run: none of them may count towards a member's startup
#          matches, and the controller must take the plant's design model only.
# Usage: outsider_test.sh SCOLE OUTSIDER SCENARIO_DIR NAME VENDOR ATTACK DIGESTS
# Run it in a network namespace of its own (unshare -Urn): its DDS traffic must reach nobody.
set -euo pipefail
exe=$1 outsider=$2 dir=$3 name=$4 vendor=$5 attack=$6 pinned=$7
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
run_id="outsider-$attack-$vendor-$$"
case $attack in
  forge) args=(--forge) ;;
  stop) args=(--listen --stop-after 50) ;;
  kill) args=(--listen --die-after 50) ;;
  early) args=(--early --domain 85 --dds "$vendor") ;;
  *) echo "unknown attack $attack"; exit 2 ;;
esac
"$outsider" --run "$run_id" "${args[@]}" --timeout-s 150 >"$out/outsider.json" 2>"$out/outsider.log" &
opid=$!
t0=$(date +%s.%N)
rc=0
# Paced at twice real time (5 s for the 1000 steps; the digest is the same paced or not), so
# that the outsider has discovered the run and acts well before it ends.
domain=()
[ "$attack" = early ] && domain=(--domain 85)
"$exe" run "$dir/$name.toml" --dds "$vendor" --run-id "$run_id" "${domain[@]}" --no-dofs --realtime 2 \
  --out "$out/run" >"$out/log" 2>&1 || rc=$?
t1=$(date +%s.%N)
if [ "$attack" = stop ]; then kill -CONT "$opid" 2>/dev/null || true; fi
wait "$opid" 2>/dev/null || true
opid=
cat "$out/outsider.json" "$out/outsider.log" || true
grep "refused a design model" "$out/log" || true
if [ "$rc" != 0 ]; then
  echo "FAIL: the run with an outsider ($attack) exited $rc"
  tail -20 "$out/log"
  exit 1
fi
python3 - "$out/run/summary.json" "$want" "$attack" "$out/outsider.json" "$t0" "$t1" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
want, attack = sys.argv[2], sys.argv[3]
lines = [json.loads(l) for l in open(sys.argv[4]) if l.strip()]
print(f"wall {float(sys.argv[6]) - float(sys.argv[5]):.2f} s; digest {s['digest']}; "
      f"rejected {s['rejected']}; refused_by {s.get('refused_by')}; failure {s.get('failure')}")
ok = s["digest"] == want and s.get("failure") is None
if attack == "forge":
    forged = sum(l.get("forged", 0) for l in lines)
    print(f"forged samples written: {forged}")
    # Every forgery reaches the actuators' or plant's inbox or the recorder and is refused.
    ok = ok and forged > 0 and s["rejected"] + sum(s.get("refused_by", {}).values()) > 0
elif attack == "early":
    ok = ok and any(l.get("mode") == "early" for l in lines)
else:
    ok = ok and any(l.get("mode") in ("stopped", "killed") for l in lines)
print("PASS" if ok else f"FAIL: pinned digest {want}")
sys.exit(0 if ok else 1)
PY
