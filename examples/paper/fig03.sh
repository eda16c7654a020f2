#!/usr/bin/env bash
# Figure 3 of the paper: vibration phase of the car body (centre) and of the equipment with
# every unit elastic at f_eq = 8 Hz (problems/paper.cfg as it is).
#
#   raw/frf_components.csv   eqtune frf --components at the centre, 3-16 Hz: the body at
#                            12.5 m, both bogie frames and every unit (absolute, and relative
#                            to the body where it is attached)
#   raw/frf_points.csv       body at 15 m and 10 m (where eq1 and eq3 hang), same grid
#   raw/frf_centre_zeta0.005.csv   body centre with the mounts' damping ratio 0.005
# The band is cut to 3-16 Hz (both split peaks, 7.4 and 12.1 Hz, lie inside).
set -euo pipefail
source "$(dirname "$0")/common.sh"

BAND=(--set 'analysis.band_Hz=[3.0,16.0]')
eqt frf --format csv --components "${BAND[@]}" "${STEP[@]}" --output "$OUT/raw/frf_components.csv"
eqt frf --format csv --at 15,10 "${BAND[@]}" "${STEP[@]}" --output "$OUT/raw/frf_points.csv"
# The same with nearly undamped mounts (damping ratio 0.005 instead of 0.06): does the body
# centre then show a sharp anti-resonance at the suspension frequency?
eqt frf --format csv "${BAND[@]}" "${STEP[@]}" --set equipment.eq1.damping_ratio=0.005 \
    --set equipment.eq2.damping_ratio=0.005 --set equipment.eq3.damping_ratio=0.005 \
    --output "$OUT/raw/frf_centre_zeta0.005.csv"
finish
