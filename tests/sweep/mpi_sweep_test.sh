#!/usr/bin/env bash
# eqtune sweep under mpirun (an -DEQTUNE_MPI=ON build): the bytes of the serial
# run of the same binary, in every format, with --at, --threads, --output; grids with more
# blocks than ranks (several rounds, the last one partial) and with fewer rows than ranks;
# errors reported once, by rank 0, with the serial exit status and nothing on stdout or in
# --output; other commands run once.
#
# usage: mpi_sweep_test.sh EQTUNE_BINARY SOURCE_DIR [MPIEXEC]
# Prints "N passed, N failed"; exit status 1 on any failure.
set -u
exe=$1
src=$2
mpiexec=${3:-mpirun}
paper=$src/problems/paper.cfg
layout=$src/problems/paper-layout.cfg
source "$src/tests/common/mpi_test.sh"
small=(--set analysis.step_Hz=0.05 --set analysis.response_step_m=0.5)
# 29 x 15 = 435 rows: 7 blocks of 64 over 3 ranks (3 rounds, the last one partial)
grid=(--vary eq1.position_m=13:20:0.25 --vary '*.frequency_Hz=6:9.5:0.25')

t0=$(date +%s.%N)

same json sweep "$paper" "${small[@]}" "${grid[@]}" --format json
check "json: 435 rows" test "$(grep -c '"values"' "$tmp/json.serial")" -eq 435
same csv sweep "$paper" "${small[@]}" "${grid[@]}" --format csv --at 12.5,3
check "csv: header and 435 rows" test "$(wc -l <"$tmp/csv.serial")" -eq 436
# each rank on 2 threads: blocks of 128 rows (4 blocks, 2 rounds); still the serial bytes
"${mpi[@]}" "$exe" sweep "$paper" "${small[@]}" "${grid[@]}" --format csv --at 12.5,3 \
  --threads 2 >"$tmp/csv.mpi2" 2>/dev/null
check "csv --threads 2 under mpirun = serial" cmp -s "$tmp/csv.serial" "$tmp/csv.mpi2"
same table sweep "$paper" "${small[@]}" "${grid[@]}"
# fewer rows than ranks: one block, ranks 1 and 2 idle
same tiny sweep "$paper" "${small[@]}" --vary 'eq1,eq3.mass_kg=800,1200' --format json
# feasibility from the optimize section of a layout problem
same layout sweep "$layout" "${small[@]}" --vary eq1.position_m=2:24:0.5 --vary eq3.position_m=2:24:2 --format csv
# mpirun -n 1 is the serial run
"$mpiexec" --allow-run-as-root -n 1 "$exe" sweep "$paper" "${small[@]}" "${grid[@]}" --format json \
  >"$tmp/json.mpi1" 2>/dev/null
check "mpirun -n 1 = serial" cmp -s "$tmp/json.serial" "$tmp/json.mpi1"

# --output: written once, by rank 0, whole; nothing on stdout
"$exe" sweep "$paper" "${small[@]}" "${grid[@]}" --format json --output "$tmp/out.serial.json" >/dev/null 2>&1
"${mpi[@]}" "$exe" sweep "$paper" "${small[@]}" "${grid[@]}" --format json \
  --output "$tmp/out.mpi.json" >"$tmp/out.stdout" 2>"$tmp/out.err"
rc=$?
check "--output: mpirun exit 0 ($rc)" test "$rc" -eq 0
check "--output: file = serial file" cmp -s "$tmp/out.serial.json" "$tmp/out.mpi.json"
check "--output: file = serial stdout" cmp -s "$tmp/json.serial" "$tmp/out.mpi.json"
check "--output: nothing on stdout" test ! -s "$tmp/out.stdout"
check "--output: no temporary file left" test -z "$(find "$tmp" -name 'out.mpi.json.tmp*')"

# errors: the serial status, one message (rank 0's), nothing on stdout, no --output file
"$exe" sweep "$paper" --vary eq1.bogus_m=1:2:1 >/dev/null 2>&1
rs=$?
"${mpi[@]}" "$exe" sweep "$paper" --vary eq1.bogus_m=1:2:1 --output "$tmp/bad.json" \
  >"$tmp/bad.stdout" 2>"$tmp/bad.err"
rm_=$?
check "bad --vary: exit 2 serial and under mpirun ($rs, $rm_)" test "$rs" -eq 2 -a "$rm_" -eq 2
check "bad --vary: one message" test "$(grep -c '^eqtune: error:' "$tmp/bad.err")" -eq 1
check "bad --vary: nothing on stdout" test ! -s "$tmp/bad.stdout"
check "bad --vary: no output file" test -z "$(find "$tmp" -name 'bad.json*')"
"${mpi[@]}" "$exe" sweep "$paper" "${small[@]}" --vary eq1.position_m=13:14:1 \
  --output "$tmp/no/such/dir.json" >"$tmp/nodir.stdout" 2>"$tmp/nodir.err"
rc=$?
# refused before computing: exit 2 on every rank, rank 0 says so
check "--output in a missing directory: exit 2 ($rc)" test "$rc" -eq 2
check "--output in a missing directory: one message" \
  test "$(grep -c '^eqtune: error:' "$tmp/nodir.err")" -eq 1
# a problem on stdin reaches rank 0 only: refused, once, naming the rank that could not read it
"${mpi[@]}" "$exe" sweep - "${small[@]}" --vary eq1.position_m=13:14:1 <"$paper" \
  >"$tmp/stdin.stdout" 2>"$tmp/stdin.err"
rc=$?
check "problem on stdin under mpirun: refused ($rc)" test "$rc" -ne 0
check "problem on stdin: one message naming the rank" \
  test "$(grep -c '^eqtune: error: .*rank [12] of 3' "$tmp/stdin.err")" -eq 1
check "problem on stdin: nothing on stdout" test ! -s "$tmp/stdin.stdout"

# other commands run on rank 0 only: the serial output once, the serial status
same peaks peaks "$paper" "${small[@]}" --format json
"${mpi[@]}" "$exe" peaks "$src/no-such-problem.cfg" >/dev/null 2>"$tmp/peaks-bad.err"
rc=$?
check "peaks with a missing file: exit 2 under mpirun ($rc)" test "$rc" -eq 2
check "peaks with a missing file: one message" \
  test "$(grep -c '^eqtune: error:' "$tmp/peaks-bad.err")" -eq 1

t1=$(date +%s.%N)
awk -v a="$t0" -v b="$t1" 'BEGIN { printf "mpi sweep tests: %.1f s\n", b - a }'
mpi_finish
