#!/usr/bin/env bash
# scole run writes the record and the figures; scole plot redraws them; bad input is named.
set -euo pipefail
scole="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$scole" run fig6_roll30_udc10 --inprocess --out "$dir/run" > "$dir/log"
for f in energy effort antenna_rotation maneuver shuttle_torque timelapse; do
  test -s "$dir/run/$f.png" || { echo "missing $f.png"; exit 1; }
  # PNG signature
  head -c 8 "$dir/run/$f.png" | od -An -tx1 | grep -q "89 50 4e 47" || { echo "$f.png is not a PNG"; exit 1; }
done
rm "$dir/run/"*.png
"$scole" plot "$dir/run" > /dev/null
test -s "$dir/run/timelapse.png"
# A missing record: exit code 2 and a message naming the file.
set +e
"$scole" plot "$dir/nothing" 2> "$dir/err"
rc=$?
set -e
test "$rc" -eq 2 || { echo "expected exit 2, got $rc"; exit 1; }
grep -q "nothing/summary.json" "$dir/err" || { cat "$dir/err"; exit 1; }
echo "plot test passed"
