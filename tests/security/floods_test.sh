#!/usr/bin/env bash
# Floods from an outsider (scole-flooder: built from the IDL and Cyclone DDS's C API alone, on
# the run's domain): for 10 s, 10000 samples a second of each topic of the run, with the run's
# run id and the lengths of the run's own samples, a few topics at once per run. Every run is
# the same paced scenario; the flooded ones must end as the clean one did (exit 0, the same
# digest), and every process's peak memory (summary.json: each member and the orchestrator)
# must stay within 1.5 x its clean peak: a flood costs CPU, never memory.
# Usage: floods_test.sh SCOLE FLOODER SCENARIO DOMAIN [GROUP...]
#   GROUP: topics flooded together in one run, comma-separated (default: every topic of the
#   run and the grants, in five runs). TOPIC:KEYS floods KEYS instances in turn (scole-flooder).
# Run it in a network namespace of its own (unshare -Urn): its DDS traffic must reach nobody.
set -euo pipefail
exe=$1 flooder=$2 scenario=$3 domain=$4
shift 4
groups=("$@")
if [ ${#groups[@]} -eq 0 ]; then
  groups=(
    "scole/design_model,scole/status,scole/maneuver_command"
    "scole/record/plant_state,scole/record/actuator_force,scole/record/measurement"
    "scole/plant_state,scole/measurement,scole/measurement/shuttle_x,scole/command:1000"
    "scole/actuator_force,scole/shadow_command:1000,scole/status:1000"
    "scole/grant"
  )
fi
source "$(dirname "$0")/outsider_env.sh"

# One run paced at real time (1400 steps of 0.01 s: 14 s), long enough for a flood of 10 s
# that begins once the run goes on (its registry entry) and waits up to 3 s for a sample to
# copy. Flooded: the topics of group $2 (none: the clean run).
run_with() {
  local tag=$1 group=$2
  local id="floods-$tag-$$"
  "$exe" run "$scenario" --steps 1400 --domain "$domain" --run-id "$id" --realtime 1 \
    --no-dofs --no-plots --out "$out/$tag" >"$out/$tag.log" 2>&1 &
  local rpid=$!
  pids+=("$rpid")
  # The run's registry entry appears once it goes on (bounded wait on a file).
  await_file "$out/registry/$id.json" 30 || { echo "FAIL: run $tag did not come up"; cat "$out/$tag.log"; exit 1; }
  local fpids=() i=0 spec
  if [ -n "$group" ]; then
    IFS=, read -ra specs <<<"$group"
    for spec in "${specs[@]}"; do
      local topic=${spec%%:*} keys=1
      [ "$topic" != "$spec" ] && keys=${spec#*:}
      "$flooder" "$domain" "$id" "$topic" 10000 10 "$keys" >"$out/$tag.flood$i.json" \
        2>"$out/$tag.flood$i.log" &
      fpids+=($!)
      pids+=($!)
      i=$((i + 1))
    done
  fi
  for p in "${fpids[@]}"; do wait "$p" || { echo "FAIL: a flooder of run $tag exited $?"; exit 1; }; done
  local rc=0
  wait "$rpid" || rc=$?
  echo "$rc" >"$out/$tag.rc"
  [ "$rc" -eq 0 ] || { echo "run $tag exited $rc"; tail -20 "$out/$tag.log"; }
}
run_with clean ""
n=0
for g in "${groups[@]}"; do
  run_with "flood$n" "$g"
  n=$((n + 1))
done
python3 - "$out" "$n" <<'PY'
import glob, json, sys
d, n = sys.argv[1], int(sys.argv[2])
ok = True
def check(cond, what):
    global ok
    if not cond:
        ok = False
        print("FAIL:", what)
def peaks(tag):
    s = json.load(open(f"{d}/{tag}/summary.json"))
    return s, {p["component"]: p["peak_rss_kb"] for p in s["processes"]}
clean, base = peaks("clean")
check(open(f"{d}/clean.rc").read().strip() == "0" and clean.get("failure") is None,
      "the clean run failed")
print(f"clean: digest {clean['digest']}; peak RSS kB: " +
      ", ".join(f"{k} {v}" for k, v in base.items()))
for i in range(n):
    tag = f"flood{i}"
    floods = [json.load(open(f)) for f in sorted(glob.glob(f"{d}/{tag}.flood*.json"))]
    for f in floods:
        print(f"{tag}: {f['topic']} x{f['keys']} keys: {f['written']} written in "
              f"{f['seconds']} s ({f['rate']}/s, {f['template']})")
    rc = open(f"{d}/{tag}.rc").read().strip()
    check(rc == "0", f"{tag}: exit {rc}")
    try:
        hit, peak = peaks(tag)
    except (OSError, ValueError):
        check(False, f"{tag}: no summary")
        continue
    check(hit.get("failure") is None, f"{tag}: failed: {hit.get('failure')}")
    check(hit["digest"] == clean["digest"], f"{tag}: digest {hit['digest']}, not the clean one's")
    check(sum(f["written"] for f in floods) > 0, f"{tag}: nothing was written")
    refused = sum(hit.get("refused_by", {}).values()) if isinstance(hit.get("refused_by"), dict) else None
    print(f"{tag}: digest {hit['digest']}; refused {refused}; peak RSS kB (x clean):")
    worst = 0.0
    for k, v in peak.items():
        r = v / base[k] if base.get(k) else float("inf")
        worst = max(worst, r)
        print(f"  {k} {v} ({r:.2f})")
        check(r <= 1.5, f"{tag}: {k} peaked at {v} kB, {r:.2f} x its clean {base.get(k)} kB")
    print(f"{tag}: the largest ratio {worst:.2f}")
print("PASS" if ok else "FAIL")
sys.exit(0 if ok else 1)
PY
