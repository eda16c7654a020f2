#!/usr/bin/env bash
# Benchmark (not a test): which parallelism a robust search scales with. The robust tune of the
# paper vehicle (problems/paper-robust.cfg with optimize.robust = true: 2 cases x (64 samples +
# the nominal vehicle) per design) run
#   serial --threads 1                  one core
#   serial --threads 2                  the search's batches of designs on 2 threads
#   mpirun -n 2 ... --threads 1         the samples of every design over 2 ranks
# `runs` times each, alternated; prints the wall-clock medians, the speed-ups against one core
# and whether every run printed the same bytes. The MPI times include the job's start (about
# 0.5 s on this machine, measured by the `--version` run).
# usage (from the repository root, an -DEQTUNE_MPI=ON build):
#   tests/bench/robust_search_scaling.sh build-mpi/eqtune [runs] [COMMAND]
set -eu
exe=$1
runs=${2:-3}
command=${3:-tune}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpi=(mpirun --allow-run-as-root -n 2)
args=("$command" problems/paper-robust.cfg --set optimize.robust=true --format json --quiet)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/eqtune-scaling-XXXXXX")
trap 'rm -rf "$tmp"' EXIT

wall() { # wall-clock seconds of the command; its stdout into $tmp/out.$label.$i
  local label=$1 i=$2
  shift 2
  local t0 t1
  t0=$(date +%s.%N)
  "$@" >"$tmp/out.$label.$i" 2>/dev/null
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f\n", b - a }'
}
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

for i in $(seq 1 "$runs"); do
  wall t1 "$i" "$exe" "${args[@]}" --threads 1 >>"$tmp/t1"
  wall t2 "$i" "$exe" "${args[@]}" --threads 2 >>"$tmp/t2"
  wall r2 "$i" "${mpi[@]}" "$exe" "${args[@]}" --threads 1 >>"$tmp/r2"
  wall start "$i" "${mpi[@]}" "$exe" --version >>"$tmp/start"
done
same=yes
for f in "$tmp"/out.t1.* "$tmp"/out.t2.* "$tmp"/out.r2.*; do
  cmp -s "$f" "$tmp/out.t1.1" || same=no
done
t1=$(median <"$tmp/t1")
t2=$(median <"$tmp/t2")
r2=$(median <"$tmp/r2")
st=$(median <"$tmp/start")
echo "robust $command of problems/paper-robust.cfg, medians of $runs runs (wall clock, s):"
awk -v a="$t1" -v b="$t2" -v c="$r2" -v s="$st" 'BEGIN {
  printf "  serial --threads 1:        %7.2f\n", a
  printf "  serial --threads 2:        %7.2f  speed-up %.2f (batches of designs on threads)\n", b, a / b
  printf "  mpirun -n 2 --threads 1:   %7.2f  speed-up %.2f (samples over ranks; %.2f s of it the MPI start, %.2f without)\n", c, a / c, s, a / (c - s)
}'
echo "  every run printed the same bytes: $same"
[ "$same" = yes ]
