#!/usr/bin/env bash
# Figure 10 of the paper: first and second envelope peaks against the mass configuration and
# the symmetric distance.  eq1 and eq3 each 0.5...3 t in 0.5 t steps: 36 cases numbered as
# the paper does (case = 6 (i3 - 1) + i1, i3 and i1 the indices of m_eq3 and m_eq1: cases 1-6
# have m_eq3 = 0.5 t and m_eq1 = 0.5...3 t, cases 7-12 m_eq3 = 1 t, ...); eq1 = 15 + d,
# eq3 = 10 - d for d = 0...8 m (quick mode: d = 0, 3, 6); every unit elastic at 8 Hz.
#
#   raw/sweep_d<D>.json   sweep --vary eq3.mass_kg=500:3000:500 --vary eq1.mass_kg=500:3000:500
#                         (the last --vary varies fastest, so rows are in case order)
set -euo pipefail
source "$(dirname "$0")/common.sh"

if [[ "$QUICK" == 1 ]]; then DS="0 3 6"; G=(--set analysis.step_Hz=0.05)
else DS="0 1 2 3 4 5 6 7 8"; G=(--set analysis.step_Hz=0.02); fi
for D in $DS; do
    sweep "${G[@]}" --set equipment.eq1.position_m=$((15 + D)) \
        --set equipment.eq3.position_m=$((10 - D)) \
        --vary eq3.mass_kg=500:3000:500 --vary eq1.mass_kg=500:3000:500 \
        --output "$OUT/raw/sweep_d$D.json"
done
finish
