#!/usr/bin/env bash
# A paratol batch as N shards in separate processes on one machine (or on several, with
# GNU parallel's --sshlogin), then merged (docs/batch.md explains when this pays).
#
#   PARATOL_SHARDS=3 bash docs/batch/parallel.sh designs/*.yaml --variants designs/doe.csv
#
# Arguments: the designs and options of `paratol batch`, except --shard, --out and --threads (or --jobs).
# Environment:
#   PARATOL             the paratol binary (default: `paratol` on PATH)
#   PARATOL_SHARDS      N, the number of shards (default: the number of cores)
#   PARATOL_JOBS        worker threads per shard (default: cores / N, at least 1)
#   PARATOL_SHARDS_DIR  the shards' parent folder (default: shards)
#   PARATOL_OUT         the merged folder (default: out/batch)
#   PARATOL_RUNNER      parallel | xargs (default: GNU parallel when installed, else
#                       xargs -P, which runs the same shards the same way)
# Exit code: the merged batch's verdict, as `paratol batch` (0, 1, 2); a shard that did
# not finish stops the script before the merge.
set -euo pipefail

paratol=${PARATOL:-paratol}
cores=$(nproc)
n=${PARATOL_SHARDS:-$cores}
jobs=${PARATOL_JOBS:-$(((cores / n) > 1 ? cores / n : 1))}
shards=${PARATOL_SHARDS_DIR:-shards}
out=${PARATOL_OUT:-out/batch}
if command -v parallel >/dev/null; then runner=${PARATOL_RUNNER:-parallel}; else runner=${PARATOL_RUNNER:-xargs}; fi

mkdir -p "$shards"
for ((k = 1; k <= n; k++)); do
    # Read by merge only and written last: its presence afterwards says shard k finished.
    rm -f "$shards/$k/batch.json"
done

# Each shard's exit code is its designs' verdict (1, 2 are results, not failures), so the
# runner's own status is not the test; the shards' batch.json files are.
case $runner in
parallel)
    parallel -q --line-buffer "$paratol" batch "$@" --shard {}/"$n" --out "$shards"/{} \
        --threads "$jobs" --quiet ::: $(seq 1 "$n") || true
    ;;
xargs)
    seq 1 "$n" | xargs -P "$n" -I{} "$paratol" batch "$@" --shard {}/"$n" --out "$shards"/{} \
        --threads "$jobs" --quiet || true
    ;;
*)
    echo "parallel.sh: PARATOL_RUNNER is $runner; expected parallel or xargs" >&2
    exit 2
    ;;
esac

dirs=()
for ((k = 1; k <= n; k++)); do
    if [[ ! -f $shards/$k/batch.json ]]; then
        echo "parallel.sh: shard $k/$n did not finish ($shards/$k/batch.json missing); see its messages above" >&2
        exit 2
    fi
    dirs+=("$shards/$k")
done
exec "$paratol" merge "${dirs[@]}" --out "$out"
