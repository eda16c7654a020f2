#!/usr/bin/env bash
# Figure 11 of the paper: first and second envelope peaks against the suspension frequency,
# the symmetric distance and the mass (the paper's slice diagram).  Our grid: f_eq = 4...14 Hz
# in 0.25 Hz steps, common to all three units (as in Figure 2); eq1 = 15 + d, eq3 = 10 - d,
# d = 0...8 m; side masses m_eq1 = m_eq3 = 0.5...3 t in 0.5 t steps (balanced, so "total
# mass" is one number: 2 m_eq1 + 5 t).  Quick mode: f_eq in 1 Hz steps, d = 0, 3, 6 m, side
# masses 0.5, 1.5, 3 t.
#
#   raw/sweep_d<D>.json   sweep --vary eq1,eq3.mass_kg=... --vary '*.frequency_Hz=...'
#   raw/rigid_d<D>.json   sweep --vary eq1,eq3.mass_kg=... with every unit rigid
#   raw/peaks_baseline.json  eqtune peaks of problems/paper.cfg as it is (d = 0, 1 t, 8 Hz)
# The paper says which frequencies "reduce" a peak without saying against what; analyse.py
# reports both readings: below the peak of the initial design (peaks_baseline.json) and
# below the rigid-mount peak of the same layout and masses (rigid_d<D>.json).
set -euo pipefail
source "$(dirname "$0")/common.sh"

if [[ "$QUICK" == 1 ]]; then
    DS="0 3 6"; MASS=500,1500,3000; FREQ=4:14:1; G=(--set analysis.step_Hz=0.05)
else
    DS="0 1 2 3 4 5 6 7 8"; MASS=500:3000:500; FREQ=4:14:0.25; G=(--set analysis.step_Hz=0.02)
fi
eqt peaks --format json "${G[@]}" --output "$OUT/raw/peaks_baseline.json"
for D in $DS; do
    sweep "${G[@]}" --set equipment.eq1.position_m=$((15 + D)) \
        --set equipment.eq3.position_m=$((10 - D)) \
        --vary eq1,eq3.mass_kg=$MASS --vary "*.frequency_Hz=$FREQ" \
        --output "$OUT/raw/sweep_d$D.json"
    sweep "${G[@]}" "${ALL_RIGID[@]}" --set equipment.eq1.position_m=$((15 + D)) \
        --set equipment.eq3.position_m=$((10 - D)) --vary eq1,eq3.mass_kg=$MASS \
        --output "$OUT/raw/rigid_d$D.json"
done
finish
