#!/usr/bin/env bash
# Figure 8 of the paper: envelope curves against the position of eq3 (10 m down to 2 m in
# 1 m steps) with eq1 at (a) 17 m, (b) 19 m, (c) 21 m.
#
#   raw/envelope_x1_<X1>_x3_<X3>.csv, raw/peaks_x1_<X1>_x3_<X3>.json
set -euo pipefail
source "$(dirname "$0")/common.sh"

for X1 in 17 19 21; do
    for X3 in 10 9 8 7 6 5 4 3 2; do
        POS=(--set "equipment.eq1.position_m=$X1" --set "equipment.eq3.position_m=$X3")
        eqt envelope --format csv "${STEP[@]}" "${POS[@]}" \
            --output "$OUT/raw/envelope_x1_${X1}_x3_$X3.csv"
        eqt peaks --format json "${STEP[@]}" "${POS[@]}" \
            --output "$OUT/raw/peaks_x1_${X1}_x3_$X3.json"
    done
done
finish
