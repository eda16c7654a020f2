#!/usr/bin/env bash
# Reproduce the paper's Figures 2-11 and check its trend statements.
#
#   examples/paper/run-all.sh [--quick] [--out DIR] [EQTUNE]
#
# EQTUNE: the eqtune binary (default build/eqtune, relative to the current directory or the
# repository root).  Writes DIR/fig02 ... DIR/fig11 (default examples/paper/out, or
# examples/paper/out-quick with --quick), each with raw/ (what eqtune printed),
# commands.txt, summary.json and figNN.svg, then runs check_trends.py on DIR and exits with
# its status (1 if a reproduced trend failed).
#
# --quick: coarse grids for the trend test (0.05 Hz frequency grid, fewer curves, 1 Hz
# suspension-frequency steps and fewer distances and masses in Figures 10-11); well under a
# minute.  The full run takes about a minute on two cores (docs/studies.md).
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

QUICK=0
OUT=""
EQ=""
while [[ $# -gt 0 ]]; do
    case "$1" in
        --quick) QUICK=1 ;;
        --out) OUT="$2"; shift ;;
        --out=*) OUT="${1#--out=}" ;;
        -h|--help) sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        -*) echo "run-all.sh: unknown option $1" >&2; exit 2 ;;
        *) EQ="$1" ;;
    esac
    shift
done
if [[ -z "$OUT" ]]; then
    if [[ "$QUICK" == 1 ]]; then OUT="$HERE/out-quick"; else OUT="$HERE/out"; fi
fi
mkdir -p "$OUT"
export PAPER_OUT="$OUT" PAPER_QUICK="$QUICK"

ms() { echo $(( $(date +%s%N) / 1000000 )); }
secs() { local d=$(( $(ms) - $1 )); printf '%d.%d s' $(( d / 1000 )) $(( d % 1000 / 100 )); }
T0=$(ms)
for N in 02 03 04 05 06 07 08 09 10 11; do
    t=$(ms)
    bash "$HERE/fig$N.sh" ${EQ:+"$EQ"} 2> >(grep -v '^sweep.py: ' >&2)
    echo "fig$N: $(secs "$t")"
done
echo "figures: $(secs "$T0") ($([[ "$QUICK" == 1 ]] && echo quick grids || echo full grids))"
python3 "$HERE/check_trends.py" "$OUT"
