# Sourced by the tests of outsiders on a run's domain (swap_forgery_test.sh,
# grant_forgery_test.sh, floods_test.sh), each run in a network namespace of its own
# (unshare -Urn): a work folder $out (kept and named when KEEP is set), the PIDs in $pids killed
# at exit, a private run registry of the test's own, loopback up, and the Cyclone DDS
# configuration of the run's processes for the outsider too (any Cyclone DDS application takes
# it from CYCLONEDDS_URI).
out=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  if [ -n "${KEEP:-}" ]; then echo "kept $out"; else rm -rf "$out"; fi
}
trap cleanup EXIT
mkdir -m 700 "$out/registry"
export SCOLE_RUN_REGISTRY="$out/registry"
ip link set lo up 2>/dev/null || true
export CYCLONEDDS_URI="file://$SCOLE_CONFIG_DIR/cyclonedds-loopback.xml"

# Waits until the file $1 exists (another process writes it), at most $2 seconds (polled every
# 20 ms); whether it does.
await_file() {
  local i
  for ((i = 0; i < $2 * 50; ++i)); do [ -e "$1" ] && return 0; sleep 0.02; done
  [ -e "$1" ]
}
