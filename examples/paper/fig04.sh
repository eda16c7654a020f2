#!/usr/bin/env bash
# Figure 4 of the paper: centre FRF against the mass of the middle unit, m_eq2 = 1...7 t
# (eq1 and eq3 stay 1 t): (a) every unit rigid; (b) every unit elastic at 8 Hz, with the
# rigid 7 t case for comparison.
#
#   raw/modes_rigid.json   eqtune modes, Table 2 with every unit rigid (9.235 Hz bending)
#   raw/frf_rigid_m<M>.csv, raw/frf_elastic_m<M>.csv    M = 1...7 t
#   raw/readings/frf_rigid_m<M>_<reading>.csv           M = 1, 7 t, every unit rigid, under
#       the other readings of docs/model.md §5: modal-ratio body damping 0.015 at 9.235 Hz
#       ("modal"), and wheelbase time delays at 300 km/h ("300kmh"); and the acceleration
#       response instead of the displacement ("accel"); they show whether the direction of
#       the rigid peak's change with m_eq2 depends on the reading.
set -euo pipefail
source "$(dirname "$0")/common.sh"

eqt modes --format json "${ALL_RIGID[@]}" --output "$OUT/raw/modes_rigid.json"
for M in 1 2 3 4 5 6 7; do
    eqt frf --format csv "${STEP[@]}" "${ALL_RIGID[@]}" --set equipment.eq2.mass_kg=${M}000 \
        --output "$OUT/raw/frf_rigid_m$M.csv"
    eqt frf --format csv "${STEP[@]}" --set equipment.eq2.mass_kg=${M}000 \
        --output "$OUT/raw/frf_elastic_m$M.csv"
done
mkdir -p "$OUT/raw/readings"
for M in 1 7; do
    eqt frf --format csv "${STEP[@]}" "${ALL_RIGID[@]}" --set equipment.eq2.mass_kg=${M}000 \
        --set body.damping.model=modal_ratio --set body.damping.reference_Hz=9.235 \
        --output "$OUT/raw/readings/frf_rigid_m${M}_modal.csv"
    eqt frf --format csv "${STEP[@]}" "${ALL_RIGID[@]}" --set equipment.eq2.mass_kg=${M}000 \
        --set excitation.speed_kmh=300 --output "$OUT/raw/readings/frf_rigid_m${M}_300kmh.csv"
    eqt frf --format csv "${STEP[@]}" "${ALL_RIGID[@]}" --set equipment.eq2.mass_kg=${M}000 \
        --set analysis.quantity=acceleration --output "$OUT/raw/readings/frf_rigid_m${M}_accel.csv"
done
finish
