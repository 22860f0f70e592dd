#!/usr/bin/env bash
# After every array task of bench-nav-shards.sbatch: the whole run's results.csv and summary.json in
# $MERGED_DIR, as one unsharded run would have written them (docs/cluster.md).
#   sbatch --dependency=afterok:$jid scripts/slurm/bench-nav-merge.sbatch
#SBATCH --job-name=stereonav-bench-nav-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:10:00
#SBATCH --output=bench-nav-merge-%j.log
set -euo pipefail
STEREONAV=${STEREONAV:-stereonav}
SHARDS_DIR=${SHARDS_DIR:-bench-nav-shards}
MERGED_DIR=${MERGED_DIR:-bench-nav-merged}
exec "$STEREONAV" bench-nav merge "$SHARDS_DIR"/* --out "$MERGED_DIR"
