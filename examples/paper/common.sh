# shellcheck shell=bash disable=SC2034
# Sourced by examples/paper/figNN.sh: the eqtune binary, the problem, the output directory.
#
#   figNN.sh [EQTUNE]           EQTUNE defaults to build/eqtune (relative to the current
#                               directory, else to the repository root)
#   PAPER_OUT=DIR figNN.sh      write into DIR/figNN/ instead of examples/paper/out/figNN/
#   PAPER_QUICK=1 figNN.sh      coarse grids (the trend test's mode; see run-all.sh --quick)
#
# Every figure writes, into OUT=$PAPER_OUT/figNN/:
#   raw/          what eqtune printed (CSV/JSON), regenerated on every run
#   commands.txt  the eqtune command lines that produced raw/
#   summary.json  the numbers docs/studies.md quotes and check_trends.py asserts (analyse.py)
#   figNN.svg     the plot, and figNN.pdf (plot.py, matplotlib)

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/../.." && pwd)"
FIG="$(basename "$0" .sh)"

EQ="${1:-build/eqtune}"
if [[ ! -x "$EQ" && "$EQ" != /* && -x "$REPO/$EQ" ]]; then EQ="$REPO/$EQ"; fi
if [[ ! -x "$EQ" ]]; then
    echo "$FIG.sh: eqtune binary '$EQ' not found; give its path as the first argument" >&2
    exit 2
fi
EQ="$(cd "$(dirname "$EQ")" && pwd)/$(basename "$EQ")"

CFG="$REPO/problems/paper.cfg"
OUTROOT="${PAPER_OUT:-$HERE/out}"
mkdir -p "$OUTROOT"
OUTROOT="$(cd "$OUTROOT" && pwd)"
OUT="$OUTROOT/$FIG"
QUICK="${PAPER_QUICK:-0}"
PY="${PYTHON:-python3}"

rm -rf "$OUT"
mkdir -p "$OUT/raw"
: > "$OUT/commands.txt"

# eqt COMMAND [ARGS...]: run eqtune on problems/paper.cfg, logging the command line.
eqt() {
    local cmd="$1"; shift
    echo "eqtune $cmd problems/paper.cfg $*" | sed "s#$OUT/##g" >> "$OUT/commands.txt"
    "$EQ" "$cmd" "$CFG" --quiet "$@"
}

# sweep ARGS...: the grid of sweep.py (eqtune sweep when the binary has it, else a peaks loop).
sweep() {
    local engine="eqtune peaks, point by point"
    if [[ "${PAPER_SWEEP_FALLBACK:-0}" != 1 ]] && "$EQ" sweep --help > /dev/null 2>&1; then
        engine="eqtune sweep"
    fi
    echo "sweep problems/paper.cfg $* ($engine)" | sed "s#$OUT/##g" >> "$OUT/commands.txt"
    "$PY" "$HERE/sweep.py" "$EQ" "$CFG" "$@"
}

# Units of problems/paper.cfg: eq1 (1 t at 15 m), eq2 (5 t at 12.5 m), eq3 (1 t at 10 m).
ALL_RIGID=(--set equipment.eq1.mount=rigid --set equipment.eq2.mount=rigid
           --set equipment.eq3.mount=rigid)
all_freq() {   # all_freq F: the --set options that give every unit the frequency F
    echo --set equipment.eq1.frequency_Hz="$1" --set equipment.eq2.frequency_Hz="$1" \
         --set equipment.eq3.frequency_Hz="$1"
}

# Frequency grid of the analysis band: the problem's 0.01 Hz, 0.05 Hz in quick mode.  Peaks
# are refined to 1e-4 Hz by eqtune whatever the grid; the grid only has to resolve them.
if [[ "$QUICK" == 1 ]]; then STEP=(--set analysis.step_Hz=0.05); else STEP=(); fi

finish() {
    "$PY" "$HERE/analyse.py" "$FIG" "$OUT"
    "$PY" "$HERE/plot.py" "$FIG" "$OUT"
    echo "$FIG: $OUT/$FIG.svg"
}
