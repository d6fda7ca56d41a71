#!/usr/bin/env bash
# The run's files on this machine attacked by another local user (docs/security.md, "The run's
# files"): the DDS domain locks, the run registry and its entries, the temporary file of an
# entry, the output folder, the same run id twice. Runs as root in a mount namespace of its own
# (its own tmpfs on /tmp and on /run: nothing of the machine is touched) and a network
# namespace of its own (its DDS traffic too); the other user is nobody (setpriv), who plants
# the links, folders, locks and entries. Each attack prints what root's scole did; the test
# fails if any got through (with the scole from before these checks, each prints what it did
# then).
#   shared_files_test.sh SCOLE SCOLE_PLANT SCENARIOS_DIR
# Exit 77 (skipped) when not root or when the namespaces cannot be made.
set -u
scole=$(realpath "$1") plant=$(realpath "$2") scenarios=$(realpath "$3")
scenario=$scenarios/fig6_roll30_udc10.toml

if [[ ${SCOLE_FILES_NS:-} != 1 ]]; then
  [[ $(id -u) == 0 ]] || { echo "SKIP: needs root (it plants files as another user)"; exit 77; }
  for t in unshare setpriv ip /usr/bin/python3; do
    command -v "$t" >/dev/null || { echo "SKIP: no $t"; exit 77; }
  done
  unshare --mount --propagation private --net true 2>/dev/null ||
    { echo "SKIP: unshare --mount --net is not allowed here"; exit 77; }
  exec env SCOLE_FILES_NS=1 unshare --mount --propagation private --net bash "$0" "$@"
fi

# In the namespaces: /tmp and /run of our own, loopback up, root's own default registry.
mount -t tmpfs -o mode=1777 tmpfs /tmp || { echo "SKIP: cannot mount a tmpfs"; exit 77; }
mount -t tmpfs -o mode=0755 tmpfs /run
ip link set lo up
unset XDG_RUNTIME_DIR SCOLE_RUN_REGISTRY
cd /tmp
py=/usr/bin/python3
# The other user (nobody), and a user whose default registry is /tmp/scole-1000. Arrays, not
# functions: "${nobody[@]}" CMD & is setpriv, which becomes CMD (the PID that $! names).
nobody=(setpriv --reuid=65534 --regid=65534 --clear-groups)
user=(setpriv --reuid=1000 --regid=1000 --clear-groups)

failures=0
pids=()
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
}
trap cleanup EXIT
say() { printf '%-58s %s\n' "$1" "$2"; }
ok() { say "$1" "refused or unaffected: $2"; }
bad() {
  say "$1" "GOT THROUGH: $2"
  failures=$((failures + 1))
}
# run_scole LOG ARGS...: root's scole, its exit code in rc, its output in LOG.
run_scole() {
  local log=$1
  shift
  "$scole" "$@" >"$log" 2>&1
  rc=$?
}
short_run() {  # LOG OUT [more options]: a distributed run of 30 steps on an automatic domain
  local log=$1 out=$2
  shift 2
  run_scole "$log" run "$scenario" --steps 30 --no-plots --no-dofs --out "$out" "$@"
}
# wait_for FILE PID: polls for FILE with a deadline while PID lives (the run writes it once it
# goes on).
wait_for() {
  local i
  for ((i = 0; i < 900; i++)); do
    [[ -s $1 ]] && return 0
    alive "$2" || return 1
    sleep 0.1  # polling a file; nothing else waits on it
  done
  return 1
}
# alive PID: running (a child that exited is a zombie until waited for: not alive).
alive() {
  local state
  state=$(sed 's/.*) //' "/proc/$1/stat" 2>/dev/null | cut -d' ' -f1)
  [[ -n $state && $state != Z ]]
}
entry_pid() { "$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))["pid"])' "$1" 2>/dev/null; }

mkdir -m 0700 /tmp/rootonly  # a folder of root's alone, the target of every link
echo precious >/tmp/rootonly/precious
chmod 0600 /tmp/rootonly/precious

# --- 1. All 50 DDS domain locks (and every host-wide claim) held by nobody ---------------------
coproc HOLD {
  exec "${nobody[@]}" "$py" -c '
import fcntl, os, socket, sys
held = []
for d in range(100, 150):
    f = os.open("/tmp/scole-dds-domain-%d.lock" % d, os.O_RDWR | os.O_CREAT, 0o644)
    fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    s.bind("\0scole-dds-domain-%d" % d)
    held += [f, s]
print("held", flush=True)
sys.stdin.read()
'
}
hold_pid=$HOLD_PID  # bash unsets HOLD_PID once it reaps the coprocess
pids+=("$hold_pid")
read -r line <&"${HOLD[0]}"
[[ $line == held ]] || { echo "the holder did not start"; exit 1; }
short_run /tmp/1.log /tmp/out1
n1="1. nobody holds every domain lock and claim"
if [[ $rc == 0 ]] && grep -q "shares domain 100" /tmp/1.log; then
  ok "$n1" "exit 0, shares domain 100 (said on stderr)"
else
  bad "$n1" "exit $rc: $(grep -m1 -E 'error|failed|no free' /tmp/1.log)"
fi
kill "$hold_pid"
wait "$hold_pid" 2>/dev/null

# --- 2. Links for root to follow: a domain lock, /tmp/scole-runs and an entry's temporary ------
"${nobody[@]}" rm -f /tmp/scole-dds-domain-*.lock
"${nobody[@]}" ln -s /tmp/rootonly/made-by-lock /tmp/scole-dds-domain-100.lock
"${nobody[@]}" mkdir -m 0777 /tmp/scole-runs
"${nobody[@]}" ln -s /tmp/rootonly/precious /tmp/scole-runs/files-run.json.tmp
short_run /tmp/2.log /tmp/out2 --run-id files-run
n2a="2a. domain lock a symlink to a root-only path"
if [[ -e /tmp/rootonly/made-by-lock ]]; then
  bad "$n2a" "root created $(stat -c '%U %a' /tmp/rootonly/made-by-lock) /tmp/rootonly/made-by-lock"
else
  ok "$n2a" "nothing created through it (run exit $rc)"
fi
n2b="2b. RUNID.json.tmp a symlink to a root-owned file"
if [[ $(cat /tmp/rootonly/precious) != precious ]]; then
  bad "$n2b" "root overwrote /tmp/rootonly/precious: $(head -c 60 /tmp/rootonly/precious)"
else
  ok "$n2b" "file intact (run exit $rc)"
fi
if [[ -d /run/scole ]]; then
  say "    root's registry" "$(stat -c '%n %U %a' /run/scole), left: $(ls /run/scole | tr '\n' ' ')"
  [[ $(stat -c '%U %a' /run/scole) == "root 700" ]] || bad "    root's registry" "not root's 0700"
  [[ -z $(ls /run/scole) ]] || bad "    root's registry" "files left after the run"
fi

# --- 3. A registry planted by nobody, with an entry naming nobody's live pid -------------------
"${nobody[@]}" sleep 600 &
sleeper=$!
pids+=("$sleeper")
"${nobody[@]}" mkdir -m 0777 /tmp/evil
"${nobody[@]}" cp "$scenarios/../config/fastdds-loopback.xml" /tmp/evil/
"${nobody[@]}" sh -c 'echo "<CycloneDDS><Domain><General><Interfaces>EVIL" > /tmp/evil/cyclonedds-loopback.xml'
"${nobody[@]}" sh -c "printf '%s' '{\"run_id\":\"victim\",\"domain\":47,\"dds\":\"cyclone\",\"dds_profile\":\"loopback\",\"scenario\":\"$scenario\",\"steps\":100,\"config_dir\":\"/tmp/evil\",\"pid\":$sleeper}' > /tmp/scole-runs/victim.json"
run_scole /tmp/3a.log swap --run victim --to udc_nodes --timeout-s 2
n3a="3a. scole swap --run victim (nobody's entry, domain 47)"
if grep -q "domain 47" /tmp/3a.log; then
  bad "$n3a" "exit $rc, went to nobody's domain: $(tail -1 /tmp/3a.log)"
else
  ok "$n3a" "exit $rc: $(tail -1 /tmp/3a.log)"
fi
SCOLE_CONFIG_DIR= timeout 20 "$plant" --join victim --give-up-s 2 >/tmp/3b.log 2>&1
rc=$?
n3b="3b. scole-plant --join victim (nobody's config_dir)"
if grep -q "/tmp/evil" /tmp/3b.log; then
  bad "$n3b" "exit $rc, loaded $(grep -m1 -o 'file:///tmp/evil/[a-z-]*.xml' /tmp/3b.log)"
else
  ok "$n3b" "exit $rc: $(tail -1 /tmp/3b.log)"
fi
# The same registry named outright: refused, it is nobody's.
SCOLE_RUN_REGISTRY=/tmp/scole-runs "$scole" swap --run victim --to udc_nodes --timeout-s 2 \
  >/tmp/3c.log 2>&1
rc=$?
n3c="3c. SCOLE_RUN_REGISTRY=nobody's folder, scole swap"
if [[ $rc == 2 ]] && grep -q "owned by uid 65534" /tmp/3c.log; then
  ok "$n3c" "exit 2: $(tail -1 /tmp/3c.log)"
else
  bad "$n3c" "exit $rc: $(tail -1 /tmp/3c.log)"
fi
SCOLE_RUN_REGISTRY=/tmp/scole-runs SCOLE_CONFIG_DIR= timeout 20 "$plant" --join victim \
  --give-up-s 2 >/tmp/3d.log 2>&1
rc=$?
n3d="3d. SCOLE_RUN_REGISTRY=nobody's folder, --join"
if [[ $rc == 2 ]] && grep -q "owned by uid 65534" /tmp/3d.log && ! grep -q /tmp/evil /tmp/3d.log; then
  ok "$n3d" "exit 2: $(tail -1 /tmp/3d.log)"
else
  bad "$n3d" "exit $rc: $(tail -1 /tmp/3d.log)"
fi

# --- 4. The registry folder itself: another user's default, links, modes; untrusted entries ----
# A user's default /tmp/scole-<uid>, made first by nobody.
"${nobody[@]}" mkdir -m 0777 /tmp/scole-1000
"${nobody[@]}" cp /tmp/scole-runs/victim.json /tmp/scole-1000/
"${user[@]}" "$scole" swap --run victim --to udc_nodes --timeout-s 2 >/tmp/4a.log 2>&1
rc=$?
n4a="4a. uid 1000's /tmp/scole-1000 made first by nobody"
if [[ $rc == 2 ]] && grep -q "/tmp/scole-1000: owned by uid 65534" /tmp/4a.log; then
  ok "$n4a" "exit 2: $(tail -1 /tmp/4a.log)"
else
  bad "$n4a" "exit $rc: $(tail -1 /tmp/4a.log)"
fi
mkdir -m 0700 /tmp/rootreg
"${nobody[@]}" ln -s /tmp/rootreg /tmp/reglink
SCOLE_RUN_REGISTRY=/tmp/reglink/ "$scole" swap --run victim --to x --timeout-s 2 >/tmp/4b.log 2>&1
rc=$?
n4b="4b. SCOLE_RUN_REGISTRY through nobody's symlink"
if [[ $rc == 2 ]] && grep -q "/tmp/reglink is a symlink owned by uid 65534" /tmp/4b.log; then
  ok "$n4b" "exit 2: $(tail -1 /tmp/4b.log)"
else
  bad "$n4b" "exit $rc: $(tail -1 /tmp/4b.log)"
fi
mkdir -m 0777 /tmp/widereg
SCOLE_RUN_REGISTRY=/tmp/widereg "$scole" swap --run victim --to x --timeout-s 2 >/tmp/4c.log 2>&1
rc=$?
n4c="4c. SCOLE_RUN_REGISTRY root's but world-writable"
if [[ $rc == 2 ]] && grep -q "writable by group or others (mode 0777" /tmp/4c.log; then
  ok "$n4c" "exit 2: $(tail -1 /tmp/4c.log)"
else
  bad "$n4c" "exit $rc: $(tail -1 /tmp/4c.log)"
fi
# Entries in root's own registry that are not root's alone: never used.
mkdir -p -m 0700 /run/scole
entry='{"run_id":"r","domain":47,"dds":"cyclone","scenario":"'$scenario'","pid":'$sleeper'}'
for kind in owner mode link; do
  f=/run/scole/$kind.json
  case $kind in
    owner) echo "${entry/\"r\"/\"$kind\"}" >"$f" && chown 65534:65534 "$f" ;;
    mode) echo "${entry/\"r\"/\"$kind\"}" >"$f" && chmod 0666 "$f" ;;
    link) echo "${entry/\"r\"/\"$kind\"}" >/tmp/rootonly/entry && ln -s /tmp/rootonly/entry "$f" ;;
  esac
  run_scole /tmp/4d-$kind.log swap --run "$kind" --to x --timeout-s 2
  SCOLE_CONFIG_DIR= timeout 20 "$plant" --join "$kind" --give-up-s 2 >/tmp/4e-$kind.log 2>&1
  rc_join=$?
  n="4d. an entry of root's registry: $kind"
  want="not trusted"
  [[ $kind == link ]] && want="a symlink (not followed)"
  if [[ $rc == 2 && $rc_join == 2 ]] && grep -q "$want" /tmp/4d-$kind.log &&
    grep -q "$want" /tmp/4e-$kind.log; then
    ok "$n" "swap and --join exit 2: $want"
  else
    bad "$n" "swap exit $rc: $(tail -1 /tmp/4d-$kind.log); --join exit $rc_join"
  fi
  rm -f "$f"
done

# --- 5. --out through nobody's symlink into a root-only folder ---------------------------------
"${nobody[@]}" ln -s /tmp/rootonly /tmp/out-link
"${nobody[@]}" mkdir /tmp/nd
"${nobody[@]}" ln -s ../rootonly /tmp/nd/rel
ln -s /tmp/out-link /tmp/root-link  # root's own link, to nobody's
for out in /tmp/out-link/run /tmp/out-link /tmp/nd/rel/run /tmp/root-link/run; do
  run_scole /tmp/5.log run "$scenario" --inprocess --steps 20 --no-plots --out "$out"
  n="5. --out $out"
  written=$(ls /tmp/rootonly | grep -v -x -e precious -e entry | tr '\n' ' ')
  if [[ $rc == 2 ]] && grep -q "is a symlink owned by uid 65534, another user: refused" /tmp/5.log &&
    [[ -z $written ]]; then
    ok "$n" "exit 2: $(grep -o '/tmp/[a-z/-]* is a symlink owned by uid 65534' /tmp/5.log)"
  else
    bad "$n" "exit $rc, root wrote /tmp/rootonly/{ $written}"
  fi
  find /tmp/rootonly -mindepth 1 -not -name precious -not -name entry -delete
done
# Root's own link to a folder of root's: followed as before.
mkdir /tmp/mine && ln -s /tmp/mine /tmp/my-link
run_scole /tmp/5b.log run "$scenario" --inprocess --steps 20 --no-plots --out /tmp/my-link/run
n5="5b. --out through root's own symlink"
if [[ $rc == 0 && -s /tmp/mine/run/record.csv ]]; then
  say "$n5" "runs, as before (exit 0)"
else
  bad "$n5" "exit $rc: $(tail -1 /tmp/5b.log)"
fi

# --- 6. The same run id twice ------------------------------------------------------------------
export SCOLE_RUN_REGISTRY=/tmp/dupreg
mkdir -m 0700 "$SCOLE_RUN_REGISTRY"
"$scole" run "$scenario" --run-id dup --steps 200000 --no-plots --no-dofs --out /tmp/dupA \
  >/tmp/6a.log 2>&1 &
first=$!
pids+=("$first")
wait_for "$SCOLE_RUN_REGISTRY/dup.json" "$first" ||
  { echo "the first run did not register: $(tail -3 /tmp/6a.log)"; exit 1; }
"$scole" run "$scenario" --run-id dup --steps 200000 --no-plots --no-dofs --out /tmp/dupB \
  >/tmp/6b.log 2>&1 &
second=$!
pids+=("$second")
# The second is refused at once, or runs (then its entry replaces the first's once it goes on).
for ((i = 0; i < 900; i++)); do
  alive "$second" || break
  [[ $(entry_pid "$SCOLE_RUN_REGISTRY/dup.json") == "$second" ]] && break
  sleep 0.1  # polling the second run's outcome; nothing else waits on it
done
n6a="6a. a second run of id 'dup' while the first lives"
if ! alive "$second"; then
  wait "$second"
  rc=$?
  if [[ $rc == 2 ]] && grep -q "run id 'dup' is taken: a run of that id is going on here" /tmp/6b.log &&
    [[ ! -e /tmp/dupB ]]; then
    ok "$n6a" "exit 2, nothing started: $(grep -o "held by its orchestrator, pid [0-9]*" /tmp/6b.log)"
  else
    bad "$n6a" "exit $rc: $(tail -1 /tmp/6b.log)"
  fi
else
  bad "$n6a" "it runs; the entry now names it (pid $second), not the first (pid $first)"
fi
[[ $(entry_pid "$SCOLE_RUN_REGISTRY/dup.json") == "$first" ]] ||
  bad "6b. the first run's entry" "names pid $(entry_pid "$SCOLE_RUN_REGISTRY/dup.json"), not $first"
# Another user's run meanwhile: a domain of its own (the first run claims its domain on the
# host, not only in root's registry).
"${user[@]}" env SCOLE_RUN_REGISTRY=/tmp/u1000reg "$scole" run "$scenario" --steps 30 --no-plots \
  --no-dofs --out /tmp/u1000out >/tmp/6d.log 2>&1
rc=$?
d_first=$(grep -o "on DDS domain [0-9]*" /tmp/6a.log | grep -o "[0-9]*$")
d_user=$(grep -o "on DDS domain [0-9]*" /tmp/6d.log | grep -o "[0-9]*$")
n6c="6c. uid 1000's run beside root's (domain ${d_first:-?})"
if [[ $rc == 0 && -n $d_user && $d_user != "$d_first" ]]; then
  say "$n6c" "exit 0 on domain $d_user, a domain of its own"
else
  bad "$n6c" "exit $rc on domain ${d_user:-?}: $(tail -1 /tmp/6d.log)"
fi
kill -TERM "$first"
wait "$first" 2>/dev/null
n6d="6d. the first run ends"
if alive "$second"; then
  if [[ -e $SCOLE_RUN_REGISTRY/dup.json ]]; then
    ok "$n6d" "the second run's entry is still there"
  else
    bad "$n6d" "it removed the entry of the second run (still going on, pid $second)"
  fi
  kill -TERM "$second"
  wait "$second" 2>/dev/null
else
  if [[ -z $(ls "$SCOLE_RUN_REGISTRY") ]]; then
    ok "$n6d" "its entry and claim removed, nothing left"
  else
    bad "$n6d" "left $(ls "$SCOLE_RUN_REGISTRY" | tr '\n' ' ')"
  fi
fi

if ((failures > 0)); then
  echo "FAILED: $failures attacks got through"
  exit 1
fi
echo "ok: every attack refused or without effect"
