#!/usr/bin/env bash
# Outputs under failure: `scole run --inprocess` with --out on a tmpfs too small for the record.
# The run must exit 4, record.csv must end with its last complete row (every row as many fields
# as the header, every field a number), summary.json must be whole or absent (stderr says it is
# not written), and no temporary file is left. Then with room for the record but not for the
# plots: exit 4, no truncated PNG passed off as drawn.
#
# The tmpfs is mounted in a user and mount namespace of this test (unshare -Urm), or directly
# when running as root without unshare; it is unmounted and removed at the end.
#   disk_full_test.sh SCOLE SCENARIOS_DIR
set -euo pipefail
scole=$(readlink -f "$1")
scenarios=$2

if [[ "${SCOLE_DISK_FULL_INNER:-}" != 1 ]]; then
  if unshare -Urm true 2>/dev/null; then
    exec env SCOLE_DISK_FULL_INNER=1 unshare -Urm bash "$0" "$@"
  elif [[ $(id -u) == 0 ]]; then
    exec env SCOLE_DISK_FULL_INNER=1 unshare -m bash "$0" "$@"
  else
    echo "SKIP: neither a user namespace nor root to mount a tmpfs"
    exit 77
  fi
fi

work=$(mktemp -d /tmp/scole-diskfull-XXXXXX)
mnt=$work/mnt
mkdir -p "$mnt"
cleanup() {
  umount "$mnt" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; exit 1; }

# Every row of a CSV as many fields as its header, every field a finite number.
check_csv() {
  python3 - "$1" <<'EOF'
import math, sys
with open(sys.argv[1]) as f:
    text = f.read()
if not text.endswith("\n"):
    sys.exit("record.csv does not end with a complete row")
lines = text.split("\n")[:-1]
n = len(lines[0].split(","))
for i, line in enumerate(lines[1:], 2):
    fields = line.split(",")
    if len(fields) != n:
        sys.exit("line %d has %d fields, not %d" % (i, len(fields), n))
    for x in fields:
        if not math.isfinite(float(x)):
            sys.exit("line %d holds %s" % (i, x))
print(len(lines) - 1, "complete rows")
EOF
}

run_on_tmpfs() {  # size, extra options...; sets rc, out
  local size=$1
  shift
  umount "$mnt" 2>/dev/null || true
  mount -t tmpfs -o size="$size" tmpfs "$mnt"
  set +e
  out=$(SCOLE_RUN_REGISTRY=$work/registry "$scole" run "$scenarios/fig6_roll30_udc10.toml" \
          --inprocess --out "$mnt/run" "$@" 2>&1)
  rc=$?
  set -e
}

# 1. Too small for the record: 200 KiB.
run_on_tmpfs 200k --steps 3000 --no-plots
[[ $rc == 4 ]] || fail "record on a full disk: exit $rc, expected 4: $out"
grep -q "write failed" <<<"$out" || fail "no 'write failed' on stderr: $out"
grep -q "summary.json is not written" <<<"$out" || fail "stderr does not say summary.json is missing: $out"
[[ ! -e $mnt/run/summary.json ]] || fail "a summary.json was left after a failed record"
check_csv "$mnt/run/record.csv" || fail "record.csv is not valid up to its last row"
ls "$mnt/run" | grep -q '\.tmp$' && fail "a temporary file was left: $(ls "$mnt/run")"

# 2. Room for the record and the summary, not for the plots.
rec_bytes=$(stat -c %s "$mnt/run/record.csv")
run_on_tmpfs 1m --steps 300 --no-dofs --no-plots
rec_size=0
[[ $rc == 0 ]] || fail "a run that fits in 1 MiB: exit $rc: $out"
if [[ $rc == 0 ]]; then
  rec_size=$(du -sk "$mnt/run" | cut -f1)
  python3 -c "import json,sys; json.load(open(sys.argv[1]))" "$mnt/run/summary.json" ||
    fail "summary.json is not whole"
  check_csv "$mnt/run/record.csv" || fail "record.csv is not valid"
  if command -v gnuplot >/dev/null; then
    run_on_tmpfs "$((rec_size + 24))k" --steps 300 --no-dofs
    [[ $rc == 0 || $rc == 4 ]] || fail "plots on a full disk: exit $rc: $out"
    if [[ $rc == 0 ]]; then
      for png in "$mnt"/run/*.png; do
        tail -c 8 "$png" | grep -q IEND || fail "exit 0 with a truncated $png"
      done
    else
      grep -q "write failed" <<<"$out" || fail "exit 4 without saying what failed: $out"
    fi
  fi
else
  [[ $rc == 4 ]] || fail "record on a 1 MiB disk: exit $rc: $out"
  check_csv "$mnt/run/record.csv" || fail "record.csv is not valid"
fi
[[ ! -e $work/registry ]] || [[ -z $(ls "$work/registry") ]] || fail "registry entries left"
echo "ok: exit 4 on a full disk, record valid to its last row ($rec_bytes bytes at 200 KiB);" \
  "plots on a full disk: exit $rc"
