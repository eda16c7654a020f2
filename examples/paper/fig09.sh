#!/usr/bin/env bash
# Figure 9 of the paper: first and second envelope peaks for every combination of the
# positions of eq1 and eq3, in 1 m steps.  Our grid (the paper does not state its own):
# eq1 = 15...23 m and eq3 = 10...2 m, i.e. each side unit from its place in Table 2 outward
# until its 2 m footprint is 1 m from the body end.  Inward moves are excluded (eq1 at 14 m or
# eq3 at 11 m would overlap eq2's footprint at 11.5-13.5 m).  Like the paper (its Figure 8
# puts eq1 at 21 m, over bogie 1 at 21.5 m) we ignore bogie clearance.
#
#   raw/sweep.json   sweep --vary eq1.position_m=15:23:1 --vary eq3.position_m=2:10:1
#                    (eqtune sweep when the binary has it, else eqtune peaks point by point)
# The 0.02 Hz grid is used in full mode (peaks are refined to 1e-4 Hz regardless).
set -euo pipefail
source "$(dirname "$0")/common.sh"

if [[ "$QUICK" == 1 ]]; then G=(--set analysis.step_Hz=0.05); else G=(--set analysis.step_Hz=0.02); fi
sweep "${G[@]}" --vary eq1.position_m=15:23:1 --vary eq3.position_m=2:10:1 \
    --output "$OUT/raw/sweep.json"
finish
