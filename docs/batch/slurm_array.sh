#!/usr/bin/env bash
# One shard of a paratol batch per task of a SLURM job array (docs/batch.md explains it).
#
#   jid=$(sbatch --parsable --array=1-8 --export=ALL,PARATOL_SHARDS=8 \
#         docs/batch/slurm_array.sh designs/*.yaml --variants designs/doe.csv --plots)
#   sbatch --dependency=afterok:${jid%%;*} --export=ALL,PARATOL_SHARDS=8 docs/batch/merge.sh out/batch
#
# Arguments: the designs and options of `paratol batch`, except --shard and --out, which
# this script sets (and --threads, set from the task's CPUs). Environment:
#   PARATOL             the paratol binary (default: `paratol` on PATH)
#   PARATOL_SHARDS      N, the number of shards (default: the array's task count)
#   PARATOL_SHARDS_DIR  the shards' parent folder (default: shards); task K writes K/ in it
#
# Task K runs `paratol batch … --shard K/N --out shards/K`. A batch verdict is a finished
# shard: exit 1 (some design misses a requirement) or 2 with batch.json written (some
# design had an input error, said in its row), so the task succeeds and the merge job
# runs; the merge's exit code is the batch's verdict. Any other failure (a usage error,
# a crash, a kill) fails the task and holds the merge.
#
# Memory (measured with benches/disk_scale.sh, docs/batch.md "Large tables"): the whole
# table's listing (160 MB for 100 000 rows), the shard's rows and reports (about 17 kB a
# design) and the designs in flight (a few MB each); by these figures 1G holds a shard
# of up to 40 000 designs of a 100 000-row table. Raise it for larger shards, or for
# robots whose grids are large (each design in flight holds its grid's results).
#SBATCH --job-name=paratol-batch
#SBATCH --array=1-8
#SBATCH --cpus-per-task=2
#SBATCH --mem=1G
#SBATCH --time=01:00:00
#SBATCH --output=paratol-batch-%A_%a.log
set -euo pipefail

paratol=${PARATOL:-paratol}
k=${SLURM_ARRAY_TASK_ID:?not a SLURM array task: submit with sbatch --array=1-N}
n=${PARATOL_SHARDS:-${SLURM_ARRAY_TASK_COUNT:?set PARATOL_SHARDS to the number of shards}}
shards=${PARATOL_SHARDS_DIR:-shards}
if ! [[ $k =~ ^[0-9]+$ && $n =~ ^[0-9]+$ ]] || ((k < 1 || k > n)); then
    echo "slurm_array.sh: task $k is not one of the shards 1..$n (submit with --array=1-$n)" >&2
    exit 2
fi

jobs=()
if [[ -n ${SLURM_CPUS_PER_TASK:-} && " $* " != *" --threads "* && " $* " != *" --threads="* && " $* " != *" --jobs "* && " $* " != *" --jobs="* ]]; then
    jobs=(--threads "$SLURM_CPUS_PER_TASK")
fi

dir=$shards/$k
# batch.json is written last and read by merge only (--resume reads the design folders):
# removed first, its presence afterwards says this run finished.
rm -f "$dir/batch.json"
mkdir -p "$shards"
status=0
# (${jobs[@]+…}: an empty array under `set -u` before bash 4.4, as on older clusters)
"$paratol" batch "$@" --shard "$k/$n" --out "$dir" ${jobs[@]+"${jobs[@]}"} || status=$?
if [[ -f $dir/batch.json ]] && ((status <= 2)); then
    echo "shard $k/$n finished in $dir (paratol batch exit $status)"
    exit 0
fi
echo "shard $k/$n failed: paratol batch exit $status, $dir/batch.json not written" >&2
exit $((status == 0 ? 1 : status))
