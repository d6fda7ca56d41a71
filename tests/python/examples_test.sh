#!/usr/bin/env bash
# The example scripts that need no DDS (examples/python): each runs and says what it should.
# Usage: examples_test.sh PYTHON SOURCE_DIR
set -euo pipefail
py=$1 src=$2
work=$(mktemp -d /tmp/scole-pyex.XXXXXX)
trap 'rm -rf "$work"' EXIT
cd "$work"
"$py" "$src/examples/python/modes.py" >modes.txt
grep -q '^elastic mode  1: ' modes.txt || { cat modes.txt; echo "FAIL: modes.py"; exit 1; }
"$py" "$src/examples/python/edit_and_run.py" fig6_roll30_udc10 200 >run.txt
cat modes.txt run.txt
[ "$(grep -c ': 201 steps, digest ' run.txt)" = 2 ] || { echo "FAIL: edit_and_run.py"; exit 1; }
# The two values of R give two runs.
d=$(grep -o 'digest [0-9a-f]*' run.txt | sort -u | wc -l)
[ "$d" = 2 ] || { echo "FAIL: the edit of controller.R changed nothing"; exit 1; }
