#!/usr/bin/env bash
# The disk attack tests (tests/disk_attacks.rs) run against another build of paratol, by
# hand, to show which attacks that build falls to:
#
#   bash benches/disk_attacks_old.sh OLD_PARATOL [TEST_NAME_FILTER]
#
# The tests start the binary whose path cargo compiled into them (target/release/paratol
# here): this script builds the test executable, puts OLD_PARATOL in that place for the
# run, and puts the real binary back afterwards (also when interrupted). Prints each
# test's verdict and exits with the test executable's status (non-zero when any attack
# test fails, as it must against a build without the disk fixes).
set -uo pipefail
old=$(realpath "${1:?usage: disk_attacks_old.sh OLD_PARATOL [FILTER]}")
filter=${2:-}
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
exe=$(cargo test --release --test disk_attacks --no-run --message-format=json 2>/dev/null |
    python3 -c '
import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m.get("executable") and \
            m["target"]["name"] == "disk_attacks":
        print(m["executable"])
')
[ -x "$exe" ] || { echo "could not build the disk_attacks test executable" >&2; exit 2; }
bin=target/release/paratol
kept=$(mktemp "$root/target/release/.paratol.kept.XXXXXX")
mv -f "$bin" "$kept"
trap 'mv -f "$kept" "$bin"' EXIT
cp "$old" "$bin"
"$exe" --test-threads=1 $filter 2>&1 | grep -E -A2 '^test |^test result|panicked at'
exit "${PIPESTATUS[0]}"
