#!/usr/bin/env bash
# A small sweep run here and through a single-node Slurm started on this machine
# (slurm_cluster.sh): the table's digests must be equal case by case. Every daemon is ended by
# its PID at the end. Exit 77 (skipped) only when the daemons cannot start in this container.
set -euo pipefail
scole=$1 src=$2
work=$(mktemp -d /tmp/scole-slurm-sweep.XXXXXX)
cluster="$work/cluster"
trap 'bash "$src/tests/campaigns/slurm_cluster.sh" stop "$cluster"; rm -rf "$work"' EXIT
cat >"$work/sweep.toml" <<TOML
[sweep]
scenario = "fig6_roll30_udc10"
steps = 50
[values]
"controller.R" = [0.01, 0.05]
[random]
seed = 3
cases = 2
"scenario.seed" = { uniform_int = [0, 1000] }
"sensors.noise_std" = { uniform = [0.0, 1e-4] }
TOML
"$scole" sweep "$work/sweep.toml" --out "$work/local" --jobs 2
conf=$(bash "$src/tests/campaigns/slurm_cluster.sh" start "$cluster") || exit $?
export SLURM_CONF=$conf
timeout 300 "$scole" sweep "$work/sweep.toml" --out "$work/slurm" --slurm --wait
digests() { awk -F, 'NR > 1 { print $1, $(NF-1) }' "$1"; }
local_d=$(digests "$work/local/sweep.csv")
slurm_d=$(digests "$work/slurm/sweep.csv")
echo "local:"; echo "$local_d"; echo "slurm:"; echo "$slurm_d"
[ "$(echo "$local_d" | wc -l)" -eq 4 ] || { echo "expected 4 cases" >&2; exit 1; }
if echo "$local_d" | awk '{ if (length($2) != 64) bad = 1 } END { exit bad }'; then :; else
  echo "a case without its digest" >&2; exit 1; fi
[ "$local_d" = "$slurm_d" ] || { echo "digests differ between the local and the Slurm sweep" >&2; exit 1; }
echo "slurm sweep: the 4 digests equal the local run's"
