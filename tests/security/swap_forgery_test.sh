#!/usr/bin/env bash
# Swaps from anyone but the run's owner (scole-swap-forger: an outsider built from the IDL
# and Cyclone DDS's C API alone, on the run's domain):
#   - it floods the orchestrator with swap requests (without a proof, or with a made-up one)
#     and answers every request it sees with a forged "refused" reply;
#   - the run's owner asks for a swap at a given step with `scole swap`.
# The owner's swap must be done at its step, the forged replies ignored (and counted by
# scole swap), the forged requests dropped and counted by their writer in the summary
# (swap_requests_unproven), the orchestrator's peak memory within 1.5 x, and the run's digest
# the same as that of the same swap asked for with no outsider on the domain.
# Usage: swap_forgery_test.sh SCOLE FORGER SCENARIO DOMAIN
# Run it in a network namespace of its own (unshare -Urn): its DDS traffic must reach nobody.
set -euo pipefail
exe=$1 forger=$2 scenario=$3 domain=$4
source "$(dirname "$0")/outsider_env.sh"

# One run paced at real time (3000 steps, 30 s of run time at 0.01 s: about 30 s), the swap
# asked for at step 2500; with the forger or without.
run_with() {
  local tag=$1 forge=$2
  local id="swapforge-$tag-$$"
  "$exe" run "$scenario" --steps 3000 --domain "$domain" --run-id "$id" --realtime 4 \
    --no-dofs --no-plots --out "$out/$tag" >"$out/$tag.log" 2>&1 &
  local rpid=$!
  pids+=("$rpid")
  # The run's registry entry appears once it goes on (bounded wait on a file).
  await_file "$out/registry/$id.json" 30 || { echo "FAIL: run $tag did not come up"; cat "$out/$tag.log"; exit 1; }
  local fpid=
  if [ "$forge" = yes ]; then
    "$forger" "$domain" "$id" udc_nodes 4 >"$out/$tag.forger.json" 2>"$out/$tag.forger.log" &
    fpid=$!
    pids+=("$fpid")
  fi
  "$exe" swap --run "$id" --to udc_nodes --at-step 2500 --json --timeout-s 60 >"$out/$tag.swap.json" \
    2>"$out/$tag.swap.log" || true
  if [ -n "$fpid" ]; then wait "$fpid" || true; fi
  wait "$rpid" || { echo "FAIL: run $tag exited $?"; tail -20 "$out/$tag.log"; exit 1; }
}
run_with clean no
run_with attacked yes
cat "$out/attacked.forger.json" "$out/attacked.swap.json"
python3 - "$out" <<'PY'
import json, sys
d = sys.argv[1]
clean = json.load(open(f"{d}/clean/summary.json"))
hit = json.load(open(f"{d}/attacked/summary.json"))
swap = json.load(open(f"{d}/attacked.swap.json"))
forger = json.load(open(f"{d}/attacked.forger.json"))
unproven = hit.get("swap_requests_unproven", {})
print(f"clean digest {clean['digest']}; attacked {hit['digest']}; swaps {hit['swaps']}")
print(f"forger wrote {forger['requests']} requests, {forger['replies']} replies; "
      f"the run dropped {sum(unproven.values())} unproven requests from {len(unproven)} writer(s); "
      f"scole swap ignored {swap.get('replies_unproven', 0)} replies; state {swap['state']}")
ok = True
def check(cond, what):
    global ok
    if not cond:
        ok = False
        print("FAIL:", what)
check(hit.get("failure") is None and clean.get("failure") is None, "a run failed")
check(hit["digest"] == clean["digest"], "the attacked run's digest is not the clean one's")
check(swap["state"] == "done" and swap["step"] == 2500, "the owner's swap was not done at 2500")
check([s["step"] for s in hit["swaps"]] == [2500], "a swap other than the owner's was done")
check(forger["requests"] > 0 and sum(unproven.values()) > 0, "no forged request was counted")
check(len(hit.get("swaps_refused", [])) == 0, "forged requests were answered as refusals")
check(forger["replies"] == 0 or swap.get("replies_unproven", 0) > 0,
      "forged replies were written but scole swap counted none")
# The forged requests are dropped as they come: the orchestrator's peak memory stays within
# 1.5 x that of the clean run.
rss = lambda x: next(p["peak_rss_kb"] for p in x["processes"] if p["component"] == "orchestrator")
print(f"orchestrator peak RSS: clean {rss(clean)} kB, attacked {rss(hit)} kB")
check(rss(hit) <= 1.5 * rss(clean), "the orchestrator's memory grew past 1.5 x under the flood")
print("PASS" if ok else "FAIL")
sys.exit(0 if ok else 1)
PY
