#!/usr/bin/env bash
# Grants and membership attacked by an outsider built from the IDL and Cyclone DDS's C API
# alone (scole-grant-forger, grant_forger.c), on the run's domain, without --secure:
#   grants  forged grants (an empty roster granting every step, a roster naming the outsider
#           for every member, a finish), each with a made-up proof, and every real grant
#           written again from the outsider's participant (a replay);
#   status  every member's Status written again from the outsider's participant (a claim of
#           the member's place with all the member sent on the bus: what a stolen token was);
#   early   a flood of forged grants from before the run starts;
# in each, Commands and ActuatorForces for every step granted (what would change the state if a
# node took them). The run must exit 0 with the clean run's digest, nothing of the outsider's
# applied, and its refusals counted against the outsider's participant (summary.json
# refused_by).
# Usage: grant_forgery_test.sh SCOLE FORGER SCENARIO DOMAIN MODE [VENDOR]
# (VENDOR: the run's, cyclone or fastdds; the forger is Cyclone DDS either way.)
# Run it in a network namespace of its own (unshare -Urn): its DDS traffic must reach nobody.
set -euo pipefail
exe=$1 forger=$2 scenario=$3 domain=$4 mode=$5 vendor=${6:-cyclone}
source "$(dirname "$0")/outsider_env.sh"
steps=3000

# One run paced at 4 x real time (3000 steps of 0.01 s: about 8 s), with the forger or without.
run_with() {
  local tag=$1 forge=$2
  local id="grantforge-$tag-$$" fpid=
  if [ "$forge" = early ]; then
    "$forger" "$domain" "$id" 14 early controller >"$out/$tag.forger.json" 2>"$out/$tag.forger.log" &
    fpid=$!
    pids+=("$fpid")
    # The flood on before the run starts (it says "up" once it wrote its first forgery).
    for _ in $(seq 1 500); do grep -q up "$out/$tag.forger.log" 2>/dev/null && break; sleep 0.01; done
  fi
  "$exe" run "$scenario" --dds "$vendor" --steps "$steps" --domain "$domain" --run-id "$id" --realtime 4 \
    --no-dofs --no-plots --out "$out/$tag" >"$out/$tag.log" 2>&1 &
  local rpid=$!
  pids+=("$rpid")
  if [ "$forge" = grants ] || [ "$forge" = status ]; then
    # The run's key file appears before any member starts: the forger is there from the start.
    await_file "$out/registry/$id.key" 6 || true  # the forger starts either way
    "$forger" "$domain" "$id" 12 "$forge" controller >"$out/$tag.forger.json" 2>"$out/$tag.forger.log" &
    fpid=$!
    pids+=("$fpid")
  fi
  local rc=0
  wait "$rpid" || rc=$?
  echo "$rc" >"$out/$tag.rc"
  if [ -n "$fpid" ]; then kill -TERM "$fpid" 2>/dev/null || true; wait "$fpid" || true; fi
}
run_with clean no
run_with attacked "$mode"
cat "$out/attacked.forger.json" || true
python3 - "$out" "$mode" <<'PY'
import json, sys
d, mode = sys.argv[1], sys.argv[2]
rc = int(open(f"{d}/attacked.rc").read())
clean = json.load(open(f"{d}/clean/summary.json"))
hit = json.load(open(f"{d}/attacked/summary.json"))
try:
    forger = json.load(open(f"{d}/attacked.forger.json"))
except Exception:
    forger = None
ok = True
def check(cond, what):
    global ok
    if not cond:
        ok = False
        print("FAIL:", what)
print(f"mode {mode}: exit {rc}; clean digest {clean['digest']}; attacked {hit['digest']}")
print(f"failure: {hit.get('failure')}; refused_by: {hit.get('refused_by')}")
check(int(open(f"{d}/clean.rc").read()) == 0 and clean.get("failure") is None, "the clean run failed")
check(rc == 0 and hit.get("failure") is None, f"the attacked run exited {rc}: {hit.get('failure')}")
check(hit["digest"] == clean["digest"], "the attacked run's digest is not the clean one's")
check(hit.get("recorded_steps", hit.get("steps")) == clean.get("recorded_steps", clean.get("steps")),
      "the attacked run recorded another number of steps")
if forger is None:
    check(False, "the forger printed nothing (killed before the end of its time?)")
else:
    print(f"forger {forger['participant']}: {forger}")
    refused = hit.get("refused_by", {}).get(forger["participant"], 0)
    print(f"refused from the forger's participant: {refused}")
    wrote = forger["grants"] if mode != "status" else forger["statuses"]
    check(wrote > 0, f"the forger wrote no {'Status' if mode == 'status' else 'grant'}")
    check(refused > 0, "nothing was refused from the forger's participant")
    # Refusals are blamed on the forger alone, never on a member.
    others = {k: v for k, v in hit.get("refused_by", {}).items() if k != forger["participant"]}
    check(not others, f"refusals blamed on other participants: {others}")
    # Every member refuses the forged grants; the orchestrator the copied Status.
    check(mode == "early" or forger["seen_grants"] > 0, "the forger saw no grant of the run")
print("PASS" if ok else "FAIL")
sys.exit(0 if ok else 1)
PY
