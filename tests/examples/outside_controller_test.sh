#!/usr/bin/env bash
# The SDK end to end: installs the build into a prefix of its own, builds
# examples/outside_controller against it with find_package(scole) alone, runs the installed
# `scole` on a copy of the example's scenario (no source tree needed), lets the outside
# controller join the run by its id, swaps it in live with `scole swap`, and checks that the
# scenario with that swap scheduled (the outside controller started by [[launch]] exe) replays
# to the same digest, and that the swap changed the run.
# Usage: outside_controller_test.sh BUILD_DIR SOURCE_DIR DOMAIN
set -euo pipefail
build=$1 src=$2 domain=$3
work=$(mktemp -d /tmp/scole-sdk-test.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; for f in "$work"/*.log; do echo "--- $f"; tail -n 20 "$f"; done; exit 1; }

cmake --install "$build" --prefix "$work/prefix" >"$work/install.log" 2>&1 || fail "cmake --install"
cmake -S "$src/examples/outside_controller" -B "$work/example" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" >"$work/configure.log" 2>&1 || fail "configure the example"
cmake --build "$work/example" -j 2 >"$work/build.log" 2>&1 || fail "build the example"
pd="$work/example/pd_controller"
scole="$work/prefix/bin/scole"
[ -x "$pd" ] || fail "no pd_controller"

export SCOLE_RUN_REGISTRY="$work/registry"
unset SCOLE_CONFIG_DIR SCOLE_DATA_DIR
cp "$src/examples/outside_controller/swap_roll30_udc_to_outside_pd.toml" "$work/live.toml"
steps=6000
id="sdk-live-$$"
# Paced (x4: 15 s), so that the run is still going when the controller has joined and the
# swap lands; the digest is the same paced or not.
"$scole" run "$work/live.toml" --run-id "$id" --domain "$domain" --steps "$steps" \
  --realtime 4 --no-dofs --out "$work/live" >"$work/live.log" 2>&1 &
orch=$!; pids+=("$orch")
for _ in $(seq 300); do [ -f "$SCOLE_RUN_REGISTRY/$id.json" ] && break; kill -0 "$orch" 2>/dev/null || break; sleep 0.1; done
[ -f "$SCOLE_RUN_REGISTRY/$id.json" ] || fail "the run did not register"
"$pd" --join "$id" --instance pd >"$work/pd.log" 2>&1 &
pidpd=$!; pids+=("$pidpd")
timeout 60 "$scole" swap --run "$id" --to pd --json >"$work/swap.json" 2>"$work/swap.log" ||
  fail "scole swap exited $?: $(cat "$work/swap.json")"
state=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["state"])' "$work/swap.json")
step=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["step"])' "$work/swap.json")
[ "$state" = done ] || fail "swap state $state: $(cat "$work/swap.json")"
timeout 120 tail --pid="$orch" -f /dev/null || fail "the run did not end"
wait "$orch" || fail "scole run exited $?"
wait "$pidpd" || fail "pd_controller exited $?"
read_json() { python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))' "$@"; }
live=$(read_json "$work/live/summary.json" 'j["digest"]')
how=$(read_json "$work/live/summary.json" '[(s["step"], s["to"], s["how"]) for s in j["swaps"]]')
[ "$how" = "[($step, 'pd', 'live')]" ] || fail "swaps in the summary: $how"
[ "$(read_json "$work/live/summary.json" 'j["failure"]')" = None ] || fail "the live run failed"

# The replay: the same swap scheduled, the outside controller started by the run.
{ sed '/^\[\[launch\]\]/,$d' "$work/live.toml"
  printf '[[swap]]\nstep = %s\nfrom = "controller"\nto = "pd"\n\n[[launch]]\ncomponents = ["pd"]\nexe = "%s"\n' "$step" "$pd"
} >"$work/replay.toml"
"$scole" run "$work/replay.toml" --domain "$domain" --steps "$steps" --no-dofs --out "$work/replay" \
  >"$work/replay.log" 2>&1 || fail "the replay failed"
replay=$(read_json "$work/replay/summary.json" 'j["digest"]')
[ "$live" = "$replay" ] || fail "live digest $live, replay $replay"
# Without the swap the run is another one: the outside law did drive the actuators.
"$scole" run "$work/live.toml" --inprocess --steps "$steps" --no-dofs --out "$work/udc" >"$work/udc.log" 2>&1 || fail "the run without the swap"
udc=$(read_json "$work/udc/summary.json" 'j["digest"]')
[ "$udc" != "$live" ] || fail "the swap changed nothing"
echo "live swap to the outside controller at step $step: digest $live, its replay the same"
