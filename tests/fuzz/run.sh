#!/usr/bin/env bash
# Build the fuzz target with clang (EQTUNE_FUZZ=ON: libFuzzer, ASan, UBSan), run it once over
# its corpus (the seeds made from the tree's problem files plus every input kept by earlier
# runs: a regression run), then fuzz for SECONDS. Exit status non-zero on any finding, which
# is left in BUILD_DIR/tests/fuzz/artifacts. docs/testing.md, "Fuzzing".
# Usage: tests/fuzz/run.sh [SECONDS (default 60)] [BUILD_DIR (default build-fuzz)]
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-60}
build=${2:-build-fuzz}
CC=${CC:-clang} cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEQTUNE_FUZZ=ON \
  -DEQTUNE_BUILD_TESTS=OFF -DEQTUNE_OPENMP=OFF >/dev/null
cmake --build "$build" -j"$(nproc)" --target fuzz_problem fuzz_corpus >/dev/null
fz=$build/tests/fuzz
mkdir -p "$fz/corpus" "$fz/artifacts"
# libconfig 1.5's own leaks on some syntax errors (tests/fuzz/lsan.supp)
export LSAN_OPTIONS=suppressions=$PWD/tests/fuzz/lsan.supp
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
opts=(-timeout=10 -max_len=16384 -artifact_prefix="$fz/artifacts/")
echo "fuzz: regression run over $fz/corpus and $fz/seeds" >&2
"$fz/fuzz_problem" "${opts[@]}" -runs=0 "$fz/corpus" "$fz/seeds"
echo "fuzz: fuzzing for $seconds s" >&2
"$fz/fuzz_problem" "${opts[@]}" -max_total_time="$seconds" -print_final_stats=1 \
  "$fz/corpus" "$fz/seeds"
