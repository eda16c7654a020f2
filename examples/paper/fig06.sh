#!/usr/bin/env bash
# Figure 6 of the paper: the response curves of every response point (every 0.1 m, both ends
# included: 251 points) and their upper envelope; problems/paper.cfg as it is.
#
#   raw/frf_all.csv        eqtune frf --at 0,0.1,...,25 on a 0.05 Hz grid (coarser than the
#                          problem's 0.01 Hz to keep the file and the plot small; 251 curves)
#   raw/envelope_grid.csv  eqtune envelope on the same 0.05 Hz grid (compared point by point
#                          with the maximum of the 251 curves)
#   raw/envelope.csv       eqtune envelope on the problem's 0.01 Hz grid (the plotted envelope)
#   raw/peaks.json         eqtune peaks
# Quick mode: every 0.5 m (51 points), 0.1 Hz grid.
set -euo pipefail
source "$(dirname "$0")/common.sh"

if [[ "$QUICK" == 1 ]]; then DX=0.5; GRID=0.1; else DX=0.1; GRID=0.05; fi
AT=$("$PY" -c "import sys; d=float(sys.argv[1]); n=int(round(25/d)); print(','.join('%g' % (k*d) for k in range(n+1)))" $DX)
eqt frf --format csv --at "$AT" --set analysis.step_Hz=$GRID --output "$OUT/raw/frf_all.csv"
eqt envelope --format csv --set analysis.step_Hz=$GRID --set analysis.response_step_m=$DX \
    --output "$OUT/raw/envelope_grid.csv"
eqt envelope --format csv "${STEP[@]}" --output "$OUT/raw/envelope.csv"
eqt peaks --format json "${STEP[@]}" --output "$OUT/raw/peaks.json"
finish
