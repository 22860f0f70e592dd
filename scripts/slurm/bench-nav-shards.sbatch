#!/usr/bin/env bash
# bench-nav as a Slurm job array: array task K of N runs shard K/N into $SHARDS_DIR/K (docs/cluster.md).
#   jid=$(sbatch --parsable --array=1-16 scripts/slurm/bench-nav-shards.sbatch)
#   sbatch --dependency=afterok:$jid scripts/slurm/bench-nav-merge.sbatch
# Settings from the environment (sbatch passes it on): STEREONAV (the binary), WORLDS (--worlds),
# SHARDS_DIR, BENCH_NAV_ARGS (more flags, e.g. "--estimator ekf_vo --config robot.yaml").
#SBATCH --job-name=stereonav-bench-nav
#SBATCH --cpus-per-task=4
#SBATCH --mem-per-cpu=1G
#SBATCH --time=04:00:00
#SBATCH --output=bench-nav-%A_%a.log
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=1-N}"
: "${SLURM_ARRAY_TASK_COUNT:?not an array task: submit with sbatch --array=1-N}"
STEREONAV=${STEREONAV:-stereonav}
WORLDS=${WORLDS:-random:1..2000:hard}
SHARDS_DIR=${SHARDS_DIR:-bench-nav-shards}
# shellcheck disable=SC2086  # BENCH_NAV_ARGS is a list of flags
exec "$STEREONAV" bench-nav --worlds "$WORLDS" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" --out "$SHARDS_DIR/$SLURM_ARRAY_TASK_ID" ${BENCH_NAV_ARGS:-}
