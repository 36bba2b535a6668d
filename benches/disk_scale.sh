#!/usr/bin/env bash
# Batch tables that scale (docs/batch.md, "Large tables"), measured by hand:
#
#   cargo build --release && bash benches/disk_scale.sh [PARATOL]
#
# Designs that cost little: the five-bar at one pose, one table row each (about 40 ms of
# CPU each). Prints wall time, CPU time and peak memory (GNU time) of: fresh runs of
# FRESH and 4 x FRESH designs (default 200); resumes over 1 000, 4 000 and 10 000
# finished designs; `--shard 1/1000` and `--shard 1/100000` of a 100 000-row table.
#
# The finished designs of a resume are one computed design folder hard-linked under
# every name, with rows of equal cells (so equal input hashes): a resume verifies and
# links every folder as it would distinct ones, and computing 10 000 designs first would
# take minutes.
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
same() { # rows file: every row with the same cell
    python3 -c '
import sys
n, path = int(sys.argv[1]), sys.argv[2]
with open(path, "w") as f:
    f.write("design,joints/pass1/clearance/radial_translation\n")
    for i in range(n):
        f.write(f"v{i},7 um\n")
' "$1" "$2"
}
measure() { # label args…
    local label=$1
    shift
    /usr/bin/time -f "%e %U %S %M" -o t.txt "$paratol" batch base.yaml "$@" --quiet >/dev/null || true
    read -r wall user sys kb <t.txt
    printf '%-34s %8.2f s wall %8.2f s CPU %6d MB\n' "$label" "$wall" \
        "$(python3 -c "print($user + $sys)")" "$((kb / 1024))"
}
fresh=${FRESH:-200}
for n in $fresh $((4 * fresh)); do
    table $n t$n.csv
    measure "fresh $n designs" --variants t$n.csv --out o$n
done
same 1 one.csv
"$paratol" batch base.yaml --variants one.csv --out one --quiet >/dev/null || true
for n in 1000 4000 10000; do
    same $n r$n.csv
    mkdir r$n
    for ((i = 0; i < n; i++)); do cp -al one/v0 r$n/v$i; done
    measure "resumed $n designs" --variants r$n.csv --out r$n --resume
    grep -c ',false$' r$n/timings.csv | sed "s/^/  resumed (not recomputed): /"
done
table 100000 t100000.csv
measure "100000 rows, --shard 1/1000" --variants t100000.csv --shard 1/1000 --out s1000
measure "100000 rows, --shard 1/100000" --variants t100000.csv --shard 1/100000 --out s100000
