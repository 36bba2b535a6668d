#!/usr/bin/env bash
# The shards of docs/batch/slurm_array.sh (or docs/batch/parallel.sh) joined into one
# batch folder: batch.csv and batch.json byte for byte the unsharded run's, every design
# folder, report.html and report.md. Exit code: the batch's verdict (0 every design ok,
# 1 some miss a requirement or are not certified, 2 some had input errors).
#
#   sbatch --dependency=afterok:$jid --export=ALL,PARATOL_SHARDS=8 docs/batch/merge.sh out/batch
#   PARATOL_SHARDS=8 bash docs/batch/merge.sh out/batch          # or by hand, anywhere
#
# Argument: the merged folder (default: $PARATOL_OUT, else out/batch). Environment:
#   PARATOL, PARATOL_SHARDS (required), PARATOL_SHARDS_DIR (default: shards), as for
#   slurm_array.sh. Shards 1..N are named one by one, so a folder left from an earlier
#   run with more shards is not taken, and a missing shard is an error naming it.
#
#SBATCH --job-name=paratol-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=00:30:00
#SBATCH --output=paratol-merge-%j.log
set -euo pipefail

paratol=${PARATOL:-paratol}
n=${PARATOL_SHARDS:?set PARATOL_SHARDS to the number of shards}
shards=${PARATOL_SHARDS_DIR:-shards}
out=${1:-${PARATOL_OUT:-out/batch}}

dirs=()
for ((k = 1; k <= n; k++)); do
    dirs+=("$shards/$k")
done
exec "$paratol" merge "${dirs[@]}" --out "$out"
