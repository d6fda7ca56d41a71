#!/usr/bin/env bash
# A secured run over both vendors (--dds mixed --secure: the orchestrator, plant and sensors on
# Cyclone DDS, the controller, maneuver and actuators on Fast DDS) must complete with the digest
# of the same secured run over Cyclone alone, every process of the mixed run on the vendor
# --dds mixed names.
# Usage: secure_mixed_test.sh SCOLE SCENARIO DOMAIN [MODE]
# Run it in a network namespace of its own (unshare -Urn): its DDS traffic must reach nobody.
set -euo pipefail
exe=$1 scenario=$2 domain=$3 mode=${4:-sign}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
mkdir -m 700 "$out/registry"
export SCOLE_RUN_REGISTRY="$out/registry"
ip link set lo up 2>/dev/null || true

run() {  # run VENDOR: the secured run over VENDOR into $out/VENDOR; its exit status
  local rc=0
  "$exe" run "$scenario" --dds "$1" --secure="$mode" --domain "$domain" \
    --run-id "secure-mixed-$1-$$" --no-dofs --no-plots --out "$out/$1" >"$out/$1.log" 2>&1 ||
    rc=$?
  return "$rc"
}

rc=0
run mixed || rc=$?
if [ "$rc" != 0 ]; then
  echo "FAIL: the secured mixed run exited $rc"
  tail -20 "$out/mixed.log"
  exit 1
fi
if ! run cyclone; then
  echo "FAIL: the secured Cyclone run failed"
  tail -20 "$out/cyclone.log"
  exit 1
fi
python3 - "$out" "$mode" <<'PY'
import json, os, sys
out, mode = sys.argv[1], sys.argv[2]
s = {v: json.load(open(os.path.join(out, v, "summary.json"))) for v in ("mixed", "cyclone")}
for v, x in s.items():
    print(f"{v}: digest {x['digest']}; secure {x.get('secure')}; failure {x.get('failure')}; "
          f"rejected {x['rejected']}; wall {x.get('wall_s')} s")
vendors = {p["component"]: p["vendor"] for p in s["mixed"]["processes"]}
print(f"mixed vendors: {vendors}")
want = {"orchestrator": "cyclone", "plant": "cyclone", "sensors": "cyclone",
        "controller": "fastdds", "maneuver": "fastdds", "actuators": "fastdds"}
fails = []
for c, v in want.items():
    if vendors.get(c) != v:
        fails.append(f"{c} on {vendors.get(c)}, expected {v}")
for v, x in s.items():
    if x.get("secure") != mode or x.get("failure") is not None:
        fails.append(f"{v}: secure {x.get('secure')} (expected {mode}), failure {x.get('failure')}")
if s["mixed"]["digest"] != s["cyclone"]["digest"]:
    fails.append(f"digest {s['mixed']['digest']} over mixed, {s['cyclone']['digest']} over Cyclone")
if fails:
    print("FAIL: " + "; ".join(fails))
    sys.exit(1)
print("PASS")
PY
