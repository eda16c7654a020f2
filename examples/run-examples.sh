#!/usr/bin/env bash
# Regenerates examples/*.txt: each command of eqtune on the paper's vehicle, with its output.
# usage: examples/run-examples.sh [path/to/eqtune]   (default build/eqtune)
set -euo pipefail
cd "$(dirname "$0")/.."
exe=${1:-build/eqtune}
run() {
  local out=$1; shift
  { echo "\$ eqtune $*"; "$exe" "$@"; } > "examples/$out.txt" 2>&1 || true
}
run peaks-paper peaks problems/paper.cfg
run peaks-paper-json peaks problems/paper.cfg --format json
run modes-paper modes problems/paper.cfg
run modes-paper-rigid modes problems/paper.cfg --count 7 --set equipment.eq1.mount=rigid --set equipment.eq2.mount=rigid --set equipment.eq3.mount=rigid
run frf-paper frf problems/paper.cfg --at 0,12.5,25 --freq 5,7.5,10,12.3 --components
run envelope-paper-csv envelope problems/paper.cfg --freq 6,7,7.5,8,9,10,11,12,13 --format csv
run peaks-paper-300kmh peaks problems/paper-300kmh.cfg
run peaks-metro peaks problems/metro-19m.cfg
run peaks-emu-trailer peaks problems/emu-trailer.cfg
run whatif-same-rubber-heavier-box whatif problems/paper.cfg --set equipment.eq2.stiffness_N_m=12633093.63339438 --set equipment.eq2.mass_kg=6000
run whatif-stiffer-mounts peaks problems/paper.cfg --set equipment.eq1.frequency_Hz=10 --set equipment.eq2.frequency_Hz=10 --set equipment.eq3.frequency_Hz=10
run error-bad-value peaks problems/paper.cfg --set body.mass_kg=-30000
run tune-paper tune problems/paper-tune.cfg --quiet
run optimize-paper-layout optimize problems/paper-layout.cfg --quiet
run optimize-infeasible optimize problems/paper-layout.cfg --quiet --set optimize.constraints.min_gap_m=30
run whatif-paper-layout whatif problems/paper-layout.cfg --set equipment.eq1.position_m=17
run whatif-paper-layout-optimized whatif problems/paper-layout.cfg --quiet --optimize --set equipment.eq2.mass_kg=7000
run pareto-paper pareto problems/paper-pareto.cfg --quiet
"$exe" optimize problems/paper-layout.cfg --quiet --report examples/report-paper-layout > /dev/null
run comfort-paper comfort problems/paper-comfort.cfg
run tune-paper-comfort tune problems/paper-comfort-tune.cfg --quiet
run tune-emu-trailer-infeasible tune problems/emu-trailer-layout.cfg --quiet
run tune-trailer tune problems/trailer-300kmh.cfg --quiet
run tune-trailer-band-edge tune problems/trailer-300kmh.cfg --quiet --set optimize.objective=envelope_max
run peaks-bending-split peaks problems/paper.cfg --set analysis.peak_pair=bending_split
run robust-paper robust problems/paper-robust.cfg
run robust-paper-nominal-optimum robust problems/paper-robust.cfg --set equipment.eq1.frequency_Hz=5.355 --set equipment.eq2.frequency_Hz=5.355 --set equipment.eq3.frequency_Hz=5.355
