#!/usr/bin/env bash
# A controller written in Python (examples/python/udc_controller.py: scole.laws.UdcController
# on the C++ node runtime) swapped in live for the C++ decentralized UDC controller: it joins
# the run by its id, `scole swap` makes it drive, and the run's digest must equal the in-process
# run without the swap (the Python law does the same floating-point operations in the same
# order); the scenario with that swap scheduled at the step it took (the Python controller
# started by the run through [[launch]] command) must replay to the same digest.
# Usage: python_controller_test.sh BUILD_DIR SOURCE_DIR PYTHON DOMAIN
set -euo pipefail
build=$1 src=$2 py=$3 domain=$4
work=$(mktemp -d /tmp/scole-pyctl-test.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; for f in "$work"/*.log; do echo "--- $f"; tail -n 20 "$f"; done; exit 1; }
read_json() { "$py" -c 'import json,sys; j=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))' "$@"; }

scole="$build/bin/scole"
ctl="$src/examples/python/udc_controller.py"
export SCOLE_RUN_REGISTRY="$work/registry"
cp "$src/examples/python/swap_udc_to_python_udc.toml" "$work/live.toml"
steps=3000

# The C++ law throughout.
"$scole" run "$work/live.toml" --inprocess --steps "$steps" --no-dofs --no-plots --out "$work/cpp" \
  >"$work/cpp.log" 2>&1 || fail "the run without the swap"
cpp=$(read_json "$work/cpp/summary.json" 'j["digest"]')

# Live: the Python controller joins by the run id and is swapped in.
id="py-live-$$"
# Paced (x2: 15 s), so that the run is still going when the controller has joined and the
# swap lands; the digest is the same paced or not.
"$scole" run "$work/live.toml" --run-id "$id" --domain "$domain" --steps "$steps" \
  --realtime 2 --no-dofs --no-plots --out "$work/live" >"$work/live.log" 2>&1 &
orch=$!; pids+=("$orch")
for _ in $(seq 300); do [ -f "$SCOLE_RUN_REGISTRY/$id.json" ] && break; kill -0 "$orch" 2>/dev/null || break; sleep 0.1; done
[ -f "$SCOLE_RUN_REGISTRY/$id.json" ] || fail "the run did not register"
"$py" "$ctl" --join "$id" --instance pyudc >"$work/pyudc.log" 2>&1 &
pidpy=$!; pids+=("$pidpy")
timeout 60 "$scole" swap --run "$id" --to pyudc --json >"$work/swap.json" 2>"$work/swap.log" ||
  fail "scole swap exited $?: $(cat "$work/swap.json")"
state=$(read_json "$work/swap.json" 'j["state"]')
step=$(read_json "$work/swap.json" 'j["step"]')
[ "$state" = done ] || fail "swap state $state: $(cat "$work/swap.json")"
timeout 120 tail --pid="$orch" -f /dev/null || fail "the run did not end"
wait "$orch" || fail "scole run exited $?"
wait "$pidpy" || fail "udc_controller.py exited $?"
live=$(read_json "$work/live/summary.json" 'j["digest"]')
how=$(read_json "$work/live/summary.json" '[(s["step"], s["to"], s["how"]) for s in j["swaps"]]')
[ "$how" = "[($step, 'pyudc', 'live')]" ] || fail "swaps in the summary: $how"
[ "$(read_json "$work/live/summary.json" 'j["failure"]')" = None ] || fail "the live run failed"
# The Python law computed every step from the swap on (and the shadow steps before it).
n=$(sed -n 's/.*computed \([0-9]*\) steps.*/\1/p' "$work/pyudc.log")
[ -n "$n" ] && [ "$n" -ge $((steps - step)) ] || fail "the Python law computed '$n' steps, the swap was at $step of $steps"
[ "$live" = "$cpp" ] || fail "live digest $live with the Python law from step $step, C++ throughout $cpp"

# The replay: the same swap scheduled, the Python controller started by the run.
{ sed '/^\[\[launch\]\]/,$d' "$work/live.toml"
  printf '[[swap]]\nstep = %s\nfrom = "controller"\nto = "pyudc"\n\n[[launch]]\ncomponents = ["pyudc"]\nexe = "%s"\ncommand = "{exe} %s {args}"\n' \
    "$step" "$py" "$ctl"
} >"$work/replay.toml"
"$scole" run "$work/replay.toml" --domain "$domain" --steps "$steps" --no-dofs --no-plots \
  --out "$work/replay" >"$work/replay.log" 2>&1 || fail "the replay failed"
replay=$(read_json "$work/replay/summary.json" 'j["digest"]')
[ "$replay" = "$live" ] || fail "live digest $live, replay $replay"
echo "live swap to the Python UDC controller at step $step of $steps: digest $live, the C++ run's; its replay the same"
grep 'computed' "$work/pyudc.log"
echo "steps/s: live $(read_json "$work/live/summary.json" 'j["steps_per_s"]'), replay $(read_json "$work/replay/summary.json" 'j["steps_per_s"]')"
