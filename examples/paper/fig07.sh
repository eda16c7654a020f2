#!/usr/bin/env bash
# Figure 7 of the paper: envelope curves when eq1 and eq3 move symmetrically away from the
# centre in 1 m steps: eq1 = 15 + d, eq3 = 10 - d, d = 0...8 m (eq3 at 2 m, eq1 at 23 m:
# footprints still on the body; the paper gives no end point; Figures 8-11 go to 6 m).
#
#   raw/envelope_d<D>.csv, raw/peaks_d<D>.json
set -euo pipefail
source "$(dirname "$0")/common.sh"

for D in 0 1 2 3 4 5 6 7 8; do
    POS=(--set equipment.eq1.position_m=$((15 + D)) --set equipment.eq3.position_m=$((10 - D)))
    eqt envelope --format csv "${STEP[@]}" "${POS[@]}" --output "$OUT/raw/envelope_d$D.csv"
    eqt peaks --format json "${STEP[@]}" "${POS[@]}" --output "$OUT/raw/peaks_d$D.json"
done
finish
