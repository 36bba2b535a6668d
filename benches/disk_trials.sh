#!/usr/bin/env bash
# Signal trials of the whole-set guarantee (docs/batch.md, "Output folders"), run by hand:
#
#   cargo build --release && bash benches/disk_trials.sh [TRIALS] [PARATOL]
#
# TRIALS (default 20) runs of `paratol batch` over an existing batch folder, and as many
# of `paratol merge` over an existing merge, each killed at a random moment, SIGKILL and
# SIGINT in turn. After each, the folder must hold one complete set — batch.csv,
# batch.json, report.html and report.md byte for byte those of the old or of the new
# set, every design folder batch.json names present with its files.sha256 intact, and no
# other — and `--resume` (or merge run again) must give the new set's bytes.
set -euo pipefail
trials=${1:-20}
paratol=$(realpath "${2:-target/release/paratol}")
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"

design() { # name play_um
    cat >"$1.yaml" <<EOF
extends: $root/tolerances/five_bar.yaml
joints:
  pass1:
    clearance: {radial_translation: $2 um}
workspace:
  prescribe:
    x: {from: -25 mm, to: 25 mm, step: 25 mm}
    y: 400 mm
requirements: {max_position_error: 1000 um}
EOF
}
mkdir old new
(cd old && for k in 1 2 3 4 5 6; do design "d$k" 5; done)
(cd new && for k in 1 2 3 4 5 6; do design "d$k" $((10 * k)); done)
files() { for k in 1 2 3 4 5 6; do echo "$1/d$k.yaml"; done; }
batch() { # set out [options]
    local set=$1 out=$2
    shift 2
    # shellcheck disable=SC2046
    "$paratol" batch $(files "$set") --out "$out" --quiet --jobs 2 "$@"
}
same() { # a b: the deterministic files equal
    for f in batch.csv batch.json report.html report.md; do
        cmp -s "$1/$f" "$2/$f" || return 1
    done
}
whole() { # dir: every design folder of batch.json there, intact, and nothing else
    local dir=$1 names
    names=$(python3 -c 'import json,sys; print("\n".join(r["design"] for r in json.load(open(sys.argv[1]))["rows"]))' "$dir/batch.json")
    for n in $names; do
        (cd "$dir/$n" && sha256sum --quiet -c files.sha256) || return 1
    done
    [[ $(find "$dir" -mindepth 1 -maxdepth 1 -type d | wc -l) == $(echo "$names" | wc -l) ]]
}
check() { # what dir old new
    if same "$2" "$3"; then which=old; elif same "$2" "$4"; then which=new; else
        echo "FAIL $1: $2 is neither the old nor the new set"; exit 1
    fi
    whole "$2" || { echo "FAIL $1: $2 ($which) is not whole"; exit 1; }
    echo "$which"
}

batch old ref_old || true
batch new ref_new || true
start=$(date +%s.%N); batch new timing >/dev/null || true; end=$(date +%s.%N)
span=$(python3 -c "print(max(0.2, $end - $start))")
echo "a fresh batch takes ${span} s; $trials trials each"
for k in 1 2 3; do batch old "so$k" --shard "$k/3" || true; batch new "sn$k" --shard "$k/3" || true; done
"$paratol" merge so1 so2 so3 --out mref_old --quiet || true
"$paratol" merge sn1 sn2 sn3 --out mref_new --quiet || true
same mref_new ref_new || { echo "FAIL: the merged shards differ from the unsharded run"; exit 1; }

declare -A seen=()
for i in $(seq 1 "$trials"); do
    sig=KILL; ((i % 2 == 0)) && sig=INT
    at=$(python3 -c "import random; print(round(random.uniform(0, $span), 3))")
    rm -rf out .out.* && cp -a ref_old out
    (batch new out >/dev/null 2>&1 || true) & pid=$!
    sleep "$at"; pkill -"$sig" -P "$pid" paratol 2>/dev/null || true; wait "$pid" || true
    state=$(check "batch $i" out ref_old ref_new)
    batch new out --resume >/dev/null 2>&1 || true
    same out ref_new || { echo "FAIL batch $i: --resume differs from the fresh run"; exit 1; }
    echo "batch trial $i: SIG$sig after ${at} s: $state set, resumed = fresh"
    seen["batch $state"]=$((${seen["batch $state"]:-0} + 1))
done
mstart=$(date +%s.%N); "$paratol" merge sn1 sn2 sn3 --out mtiming --quiet || true; mend=$(date +%s.%N)
mspan=$(python3 -c "print(max(0.05, $mend - $mstart))")
for i in $(seq 1 "$trials"); do
    sig=KILL; ((i % 2 == 0)) && sig=INT
    at=$(python3 -c "import random; print(round(random.uniform(0, $mspan), 3))")
    rm -rf m .m.* && cp -a mref_old m
    ("$paratol" merge sn1 sn2 sn3 --out m --quiet >/dev/null 2>&1 || true) & pid=$!
    sleep "$at"; pkill -"$sig" -P "$pid" paratol 2>/dev/null || true; wait "$pid" || true
    state=$(check "merge $i" m mref_old mref_new)
    "$paratol" merge sn1 sn2 sn3 --out m --quiet >/dev/null 2>&1 || true
    same m mref_new || { echo "FAIL merge $i: merging again differs"; exit 1; }
    echo "merge trial $i: SIG$sig after ${at} s (of ${mspan} s): $state set, merged again = fresh"
    seen["merge $state"]=$((${seen["merge $state"]:-0} + 1))
done
for k in "${!seen[@]}"; do echo "$k: ${seen[$k]}"; done
echo "all $((2 * trials)) trials passed"
