#!/usr/bin/env python3
"""Two `paratol analyze` results.csv files (old build, new build) compared column by column.

    python3 benches/compare_results.py OLD/results.csv NEW/results.csv [ORIENT_GAP_RAD POS_GAP_M]

Prints, for every numeric column, the largest absolute difference between the two files
(rows matched by position; both must hold the same grid), and for the four error-bound
columns whether that difference is within the gap of the branch and bound (default the
IRSbot-2 sidecar's 1e-6 rad and 1e-6 m). Text columns (statuses, booleans) are counted
where they differ. Exit 1 when a bound moved by more than its gap or the grids differ.
"""

import csv
import math
import sys

BOUNDS = {
    "orientation_error_lb_rad": 0,
    "orientation_error_ub_rad": 0,
    "position_error_lb_m": 1,
    "position_error_ub_m": 1,
}


def number(text):
    try:
        return float(text)
    except ValueError:
        return None


def main():
    if len(sys.argv) not in (3, 5):
        print(__doc__, file=sys.stderr)
        return 2
    gaps = [1e-6, 1e-6]
    if len(sys.argv) == 5:
        gaps = [float(sys.argv[3]), float(sys.argv[4])]
    with open(sys.argv[1], newline="") as f:
        old = list(csv.DictReader(f))
    with open(sys.argv[2], newline="") as f:
        new = list(csv.DictReader(f))
    if len(old) != len(new) or (old and old[0].keys() != new[0].keys()):
        print(f"the grids differ: {len(old)} rows against {len(new)}")
        return 1
    failed = False
    for column in old[0].keys() if old else []:
        largest, at, text_diffs, numeric = 0.0, None, 0, True
        for i, (a, b) in enumerate(zip(old, new)):
            x, y = number(a[column]), number(b[column])
            if x is None or y is None:
                numeric = False
                text_diffs += a[column] != b[column]
                continue
            if math.isnan(x) and math.isnan(y) or x == y:
                continue
            d = abs(x - y) if math.isfinite(x) and math.isfinite(y) else math.inf
            if d > largest:
                largest, at = d, i
        verdict = ""
        if column in BOUNDS:
            gap = gaps[BOUNDS[column]]
            ok = largest <= gap
            failed |= not ok
            verdict = f"  (gap {gap:g}: {'within' if ok else 'OUTSIDE'})"
        if numeric:
            where = "" if at is None else f" at row {at + 1}"
            print(f"{column:<28} largest difference {largest:.3e}{where}{verdict}")
        else:
            print(f"{column:<28} {text_diffs} rows differ{verdict}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
