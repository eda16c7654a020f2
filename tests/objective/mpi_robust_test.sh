#!/usr/bin/env bash
# eqtune robust under mpirun (an -DEQTUNE_MPI=ON build): the ranks share out the samples and
# the output is the bytes of the serial run of the same binary, in every format, with
# --threads and --output, on problems with several cases, shared draws and more ranks than
# some cases have samples; errors are reported once, by rank 0, with the serial exit status.
#
# usage: mpi_robust_test.sh EQTUNE_BINARY SOURCE_DIR [MPIEXEC]
# Prints "N passed, N failed"; exit status 1 on any failure.
set -u
exe=$1
src=$2
mpiexec=${3:-mpirun}
paper=$src/problems/paper-robust.cfg
cases=$src/tests/data/good/robust-cases.cfg
stiff=$src/tests/data/good/robust-stiffness.cfg
same_stderr=1
source "$src/tests/common/mpi_test.sh"

t0=$(date +%s.%N)
for f in json csv table; do
  same "paper-$f" robust "$paper" --format "$f"
done
same paper-threads robust "$paper" --format json --threads 2
same cases robust "$cases" --format json
same cases-table robust "$cases"
same stiffness robust "$stiff" --format json
# 2 samples per case: 3 tasks per case over 3 ranks, and a rank with a single task
same few-samples robust "$cases" --set scatter.samples=2 --format json
# --set changes the design every rank evaluates
same set robust "$paper" --set equipment.eq1.frequency_Hz=7.5 --format csv

# --output: written once, by rank 0, whole; nothing on stdout
"$exe" robust "$paper" --format json --output "$tmp/out.serial.json" >/dev/null 2>&1
"${mpi[@]}" "$exe" robust "$paper" --format json --output "$tmp/out.mpi.json" >"$tmp/out.stdout" 2>&1
rc=$?
check "--output: exit 0 under mpirun ($rc)" test "$rc" -eq 0
check "--output: nothing on stdout" test ! -s "$tmp/out.stdout"
check "--output: the serial file" cmp -s "$tmp/out.serial.json" "$tmp/out.mpi.json"

# a missing problem: every rank stops alike; one message, the serial status
"${mpi[@]}" "$exe" robust "$src/no-such-problem.cfg" >"$tmp/bad.out" 2>"$tmp/bad.err"
rc=$?
check "missing file: exit 2 under mpirun ($rc)" test "$rc" -eq 2
check "missing file: one message" test "$(grep -c '^eqtune: error:' "$tmp/bad.err")" -eq 1
check "missing file: nothing on stdout" test ! -s "$tmp/bad.out"

# a problem on stdin reaches rank 0 only: refused, once, naming the rank that could not read it
"${mpi[@]}" "$exe" robust - <"$paper" >"$tmp/stdin.out" 2>"$tmp/stdin.err"
rc=$?
check "stdin: exit 2 under mpirun ($rc: $(head -c 300 "$tmp/stdin.err"))" test "$rc" -eq 2
check "stdin: one message naming a rank" \
  test "$(grep -c '^eqtune: error: eqtune robust: rank [12] of 3' "$tmp/stdin.err")" -eq 1
check "stdin: nothing on stdout" test ! -s "$tmp/stdin.out"

t1=$(date +%s.%N)
awk -v a="$t0" -v b="$t1" 'BEGIN { printf "mpi robust tests: %.1f s\n", b - a }'
mpi_finish
