#!/usr/bin/env bash
# Batch tables that scale (docs/batch.md, "Large tables"), measured by hand:
#
#   cargo build --release && bash benches/disk_scale.sh [PARATOL]
#
# Designs that cost almost nothing: the five-bar at one pose, one table row each. Prints
# wall time and peak memory (GNU time) of: fresh and resumed runs of 1 000 and 4 000
# designs (cost linear in designs: 4 000 within 5x of 4 x 1 000 is the target), a resume
# over 10 000 finished designs, and `--shard 1/1000` and `--shard 1/100000` of a
# 100 000-row table.
set -euo pipefail
paratol=$(realpath "${1:-target/release/paratol}")
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
printf '%s\n' "extends: $root/tolerances/five_bar.yaml" "workspace:" "  prescribe:" \
    "    x: 0 mm" "    y: 400 mm" "requirements: {max_position_error: 1000 um}" >base.yaml
table() { # rows file
    python3 -c '
import sys
n, path = int(sys.argv[1]), sys.argv[2]
with open(path, "w") as f:
    f.write("design,joints/pass1/clearance/radial_translation\n")
    for i in range(n):
        f.write(f"v{i},{5 + i % 50} um\n")
' "$1" "$2"
}
measure() { # label args…
    local label=$1
    shift
    /usr/bin/time -f "%e %M" -o t.txt "$paratol" batch base.yaml "$@" --quiet >/dev/null || true
    read -r wall kb <t.txt
    printf '%-34s %8.2f s %8.1f MB\n' "$label" "$wall" "$((kb / 1024))"
}
for n in 1000 4000; do
    table $n t$n.csv
    measure "fresh $n designs" --variants t$n.csv --out o$n
    measure "resumed $n designs" --variants t$n.csv --out o$n --resume
done
table 10000 t10000.csv
measure "fresh 10000 designs" --variants t10000.csv --out o10000
measure "resumed 10000 designs" --variants t10000.csv --out o10000 --resume
table 100000 t100000.csv
measure "100000 rows, --shard 1/1000" --variants t100000.csv --shard 1/1000 --out s1000
measure "100000 rows, --shard 1/100000" --variants t100000.csv --shard 1/100000 --out s100000
