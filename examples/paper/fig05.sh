#!/usr/bin/env bash
# Figure 5 of the paper: FRF at four response points (centre 12.5 m, 9 m, 6 m, 3 m) with eq3
# at its place (10 m) and moved 6 m to the left (4 m); every unit elastic at 8 Hz.
#
#   raw/frf_eq3_10.csv, raw/frf_eq3_4.csv
#   raw/modes_rigid.json   eqtune modes, every unit rigid (the 9.235 Hz first bending
#                          frequency that separates the first from the second peak)
set -euo pipefail
source "$(dirname "$0")/common.sh"

eqt modes --format json "${ALL_RIGID[@]}" --output "$OUT/raw/modes_rigid.json"
for X3 in 10 4; do
    eqt frf --format csv --at 12.5,9,6,3 "${STEP[@]}" --set equipment.eq3.position_m=$X3 \
        --output "$OUT/raw/frf_eq3_$X3.csv"
done
finish
