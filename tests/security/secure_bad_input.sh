#!/usr/bin/env bash
# Bad input of --secure: each is refused before anything starts, exit 2, naming the option,
# key or file.
# Usage: secure_bad_input.sh SCOLE PLANT SCENARIO
set -uo pipefail
exe=$1 plant=$2 scenario=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
expect() {  # expect WHAT-IN-STDERR COMMAND...
  local want=$1; shift
  "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  if [ "$rc" != 2 ] || ! grep -qF -- "$want" "$tmp/err"; then
    echo "FAIL: $* -> exit $rc, stderr: $(cat "$tmp/err")"
    fails=$((fails + 1))
  else
    echo "ok: $* -> exit 2: $(head -1 "$tmp/err")"
  fi
}
expect "--secure=bogus" "$exe" run "$scenario" --secure=bogus --steps 10 --out "$tmp/run"
expect "--secure" "$exe" run "$scenario" --secure --inprocess --steps 10 --out "$tmp/run"
printf '[scenario]\nname = "x"\ndt_s = 0.01\nduration_s = 0.1\nsecure = "maybe"\n' >"$tmp/bad.toml"
expect "'scenario.secure'" "$exe" run "$tmp/bad.toml" --out "$tmp/run"
expect "$tmp/none/identity_ca.pem" "$plant" --scenario "$scenario" --run-id x --domain 5 \
  --dds cyclone --secure "$tmp/none"
[ "$fails" = 0 ] && echo PASS || { echo "FAIL: $fails"; exit 1; }
