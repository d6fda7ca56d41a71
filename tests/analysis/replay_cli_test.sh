#!/bin/bash
# scole replay as a user calls it: a run's controller replayed from its CSV and its HDF5 record
# is identical (exit 0); another gain differs (exit 4, the step and channel named); a truncated
# or corrupt record, a missing one, an unknown component or controller are bad input (exit 2,
# the file or option named).
# Usage: replay_cli.sh SCOLE_EXE
set -u
scole=$1
work=$(mktemp -d /tmp/scole-replay-cli.XXXXXX)
trap 'rm -rf "$work"' EXIT
fail=0
check() {  # check NAME EXPECTED_RC PATTERN -- command...
  local name=$1 want=$2 pattern=$3
  shift 4
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  if [ "$rc" != "$want" ] || ! grep -q -- "$pattern" <<<"$out"; then
    echo "FAIL $name: exit $rc (expected $want), output must match '$pattern':"
    echo "$out"
    fail=1
  else
    echo "ok   $name: exit $rc: $(head -c 300 <<<"$out" | tr '\n' ' ')"
  fi
}

"$scole" run fig6_roll30_udc10 --inprocess --steps 120 --record both --no-plots --no-dofs \
  --out "$work/run" >/dev/null || { echo "FAIL: the run to replay"; exit 1; }

check csv 0 "identical: 120 steps, 10 channels" -- "$scole" replay "$work/run"
check hdf5 0 "(hdf5): identical: 120 steps" -- "$scole" replay "$work/run/record.h5"
check actuators 0 "identical: 120 steps, 10 channels" -- \
  "$scole" replay "$work/run" --component actuators
check gain 4 "differs at step [0-9]*, channel .* recorded .*, replayed " -- \
  "$scole" replay "$work/run" --set controller.R=0.02
check json 4 '"identical": false' -- "$scole" replay "$work/run" --format hdf5 \
  --set controller.R=0.02 --json

# A record cut in the middle of a row, one without its commands, a corrupt HDF5 file.
cp -r "$work/run" "$work/cut"
head -c 2000 "$work/run/commands.csv" >"$work/cut/commands.csv"
check truncated-csv 2 "commands.csv: line .* incomplete" -- "$scole" replay "$work/cut"
rm "$work/cut/commands.csv"
check no-commands 2 "commands.csv: missing" -- "$scole" replay "$work/cut" --format csv
head -c 3000 "$work/run/record.h5" >"$work/cut/record.h5"
check corrupt-h5 2 "record.h5" -- "$scole" replay "$work/cut/record.h5"
check missing 2 "no-such-dir: no such record" -- "$scole" replay "$work/no-such-dir"
check component 2 "--component plant: expected controller" -- \
  "$scole" replay "$work/run" --component plant
check controller 2 "--controller nope: not a controller" -- \
  "$scole" replay "$work/run" --controller nope
check set 2 "--set" -- "$scole" replay "$work/run" --set controller.R
exit $fail
