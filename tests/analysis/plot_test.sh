#!/usr/bin/env bash
# scole run writes the record and the figures; scole plot redraws them, in a directory whose
# name has a space and a quote; bad input is named; a plot failure names its cause and exits 1.
set -euo pipefail
scole="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
dir="$tmp/it's a dir"
mkdir -p "$dir"
"$scole" run fig6_roll30_udc10 --inprocess --out "$dir/run" > "$dir/log"
for f in energy effort antenna_rotation maneuver shuttle_torque actuators timelapse; do
  test -s "$dir/run/$f.png" || { echo "missing $f.png"; cat "$dir/log"; exit 1; }
  # PNG signature
  head -c 8 "$dir/run/$f.png" | od -An -tx1 | grep -q "89 50 4e 47" || { echo "$f.png is not a PNG"; exit 1; }
done
rm "$dir/run/"*.png
"$scole" plot "$dir/run" > "$dir/plot.log"
test -s "$dir/run/timelapse.png"
# One progress line per figure, also into a file.
test "$(grep -c '\.png: ' "$dir/plot.log")" -ge 7 || { cat "$dir/plot.log"; exit 1; }

# A missing record: exit code 2 and a message naming the file.
set +e
"$scole" plot "$tmp/nothing" 2> "$tmp/err"
rc=$?
set -e
test "$rc" -eq 2 || { echo "expected exit 2, got $rc"; exit 1; }
grep -q "nothing/summary.json" "$tmp/err" || { cat "$tmp/err"; exit 1; }

# No gnuplot on PATH: exit 1, and the message says so.
mkdir "$tmp/empty"
set +e
PATH="$tmp/empty" "$scole" plot "$dir/run" > /dev/null 2> "$tmp/err"
rc=$?
set -e
test "$rc" -eq 1 || { echo "no gnuplot: expected exit 1, got $rc"; cat "$tmp/err"; exit 1; }
grep -q "gnuplot not found" "$tmp/err" || { cat "$tmp/err"; exit 1; }

# A gnuplot that fails: exit 1 for plot and for run, with gnuplot's own message.
mkdir "$tmp/fake"
printf '#!/bin/sh\necho "fake gnuplot: cannot draw" >&2\nexit 3\n' > "$tmp/fake/gnuplot"
chmod +x "$tmp/fake/gnuplot"
set +e
PATH="$tmp/fake:$PATH" "$scole" plot "$dir/run" > /dev/null 2> "$tmp/err"
rc=$?
set -e
test "$rc" -eq 1 || { echo "failing gnuplot: expected exit 1, got $rc"; exit 1; }
grep -q "gnuplot failed on .*(exit 3): fake gnuplot: cannot draw" "$tmp/err" || { cat "$tmp/err"; exit 1; }
set +e
PATH="$tmp/fake:$PATH" "$scole" run fig5_roll30_none --inprocess --steps 50 --out "$dir/run2" > /dev/null 2> "$tmp/err"
rc=$?
set -e
test "$rc" -eq 1 || { echo "run with a failing gnuplot: expected exit 1, got $rc"; exit 1; }
grep -q "plots not drawn: gnuplot failed" "$tmp/err" || { cat "$tmp/err"; exit 1; }
test -s "$dir/run2/record.csv"
echo "plot test passed"
