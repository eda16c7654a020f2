#!/usr/bin/env bash
# Figure 2 of the paper: displacement FRF at the car-body centre (12.5 m) for a common
# suspension frequency f_eq = 2...18 Hz of all three units, and with every unit rigid.
#
#   raw/modes_rigid.json, raw/modes_8Hz.json   eqtune modes (all rigid / Table 2 at 8 Hz)
#   raw/frf_rigid.csv                           centre FRF, every unit rigid
#   raw/scan/frf_feq<F>.csv                     centre FRF for f_eq = F, F = 2:18:0.25 Hz
#                                               (quick mode: 2:18:1 Hz); the plot shows
#                                               F = 2, 4, ..., 18
# The band is widened to 1.5-25 Hz (problem: 3-25 Hz) so that the lower split peak of
# f_eq = 2 Hz (at 2.3 Hz) is inside it; below 1.5 Hz the curves climb to the rigid-body
# bounce and pitch modes (0.58, 0.80 Hz), which the paper's figure leaves out.
set -euo pipefail
source "$(dirname "$0")/common.sh"

BAND=(--set 'analysis.band_Hz=[1.5,25.0]')
if [[ "$QUICK" == 1 ]]; then SCAN=$(seq -f %g 2 1 18); else SCAN=$(seq -f %g 2 0.25 18); fi

eqt modes --format json "${ALL_RIGID[@]}" --output "$OUT/raw/modes_rigid.json"
eqt modes --format json --output "$OUT/raw/modes_8Hz.json"
eqt frf --format csv "${BAND[@]}" "${STEP[@]}" "${ALL_RIGID[@]}" --output "$OUT/raw/frf_rigid.csv"
mkdir -p "$OUT/raw/scan"
for F in $SCAN; do
    # shellcheck disable=SC2046
    eqt frf --format csv "${BAND[@]}" "${STEP[@]}" $(all_freq "$F") \
        --output "$OUT/raw/scan/frf_feq$F.csv"
done
finish
