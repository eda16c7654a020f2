#!/usr/bin/env bash
# optimize, tune and pareto of a robust problem under mpirun (an -DEQTUNE_MPI=ON build): every
# rank runs the search, each robust evaluation shares its samples out over the ranks, rank 0
# writes. The output is the bytes of the serial run of the same binary, in every format, with
# --threads, --output and --report; a nominal problem runs on rank 0 alone; a time limit and a
# problem only rank 0 can read are refused once, by rank 0; Ctrl-C on one rank stops every rank
# after the same evaluation, with the best so far.
#
# usage: mpi_robust_search_test.sh EQTUNE_BINARY SOURCE_DIR [MPIEXEC]
# Prints "N passed, N failed"; exit status 1 on any failure.
set -u
exe=$1
src=$2
mpiexec=${3:-mpirun}
paper=$src/problems/paper-robust.cfg
comfort=$src/problems/paper-comfort-robust.cfg
same_stderr=1
source "$src/tests/common/mpi_test.sh"

# the study's problem, searched robustly, small enough for a test: 8 samples x 2 cases
small=(--set optimize.robust=true --set scatter.samples=8 --set optimize.algorithm.max_evaluations=40)

t0=$(date +%s.%N)
for f in json csv table; do
  same "optimize-$f" optimize "$paper" "${small[@]}" --format "$f" --threads 1
done
same optimize-threads optimize "$paper" "${small[@]}" --format json --threads 2
for f in json table; do
  same "tune-$f" tune "$paper" "${small[@]}" --format "$f" --threads 1
done
same pareto-json pareto "$paper" "${small[@]}" --format json --threads 1
same pareto-all pareto "$paper" "${small[@]}" --all --format csv --threads 1
# the comfort objective per sample (the robust comfort problem), fewer samples
same comfort-tune tune "$comfort" --set scatter.samples=4 --set optimize.algorithm.max_evaluations=20 \
  --format json --threads 1

# --threads under mpirun counts each rank's threads for its samples: the serial bytes still
"$exe" tune "$paper" "${small[@]}" --format json --threads 1 >"$tmp/thr.serial" 2>/dev/null
"${mpi[@]}" "$exe" tune "$paper" "${small[@]}" --format json --threads 2 >"$tmp/thr.mpi" 2>/dev/null
check "tune --threads 2 under mpirun = serial --threads 1" cmp -s "$tmp/thr.serial" "$tmp/thr.mpi"

# --output and --report: written once, by rank 0, whole, the serial files; nothing on stdout
"$exe" optimize "$paper" "${small[@]}" --format json --output "$tmp/out.serial.json" \
  --report "$tmp/rep.serial" >/dev/null 2>&1
"${mpi[@]}" "$exe" optimize "$paper" "${small[@]}" --format json --output "$tmp/out.mpi.json" \
  --report "$tmp/rep.mpi" >"$tmp/out.stdout" 2>&1
rc=$?
check "--output --report: exit 0 under mpirun ($rc)" test "$rc" -eq 0
check "--output --report: nothing on stdout" test ! -s "$tmp/out.stdout"
check "--output: the serial file" cmp -s "$tmp/out.serial.json" "$tmp/out.mpi.json"
check "--report: files written" test -s "$tmp/rep.mpi/index.html"
check "--report: the serial files" diff -r "$tmp/rep.serial" "$tmp/rep.mpi"

# a nominal problem: rank 0 alone, the serial bytes
same nominal optimize "$src/problems/paper-robust.cfg" --format json --threads 1
same nominal-tune tune "$src/problems/paper-tune.cfg" --format json --threads 1
# ... also when only rank 0 can read it (stdin)
"$exe" tune - --format json <"$src/problems/paper-tune.cfg" >"$tmp/nstdin.serial" 2>/dev/null
"${mpi[@]}" "$exe" tune - --format json <"$src/problems/paper-tune.cfg" >"$tmp/nstdin.mpi" 2>"$tmp/nstdin.err"
rc=$?
check "nominal on stdin: exit 0 under mpirun ($rc: $(head -c 300 "$tmp/nstdin.err"))" test "$rc" -eq 0
check "nominal on stdin: the serial bytes" cmp -s "$tmp/nstdin.serial" "$tmp/nstdin.mpi"

# a time limit under mpirun with optimize.robust: refused once, exit 2, nothing written
"${mpi[@]}" "$exe" optimize "$paper" "${small[@]}" --set optimize.algorithm.max_time_s=5 \
  >"$tmp/time.out" 2>"$tmp/time.err"
rc=$?
check "max_time_s: exit 2 under mpirun ($rc)" test "$rc" -eq 2
check "max_time_s: one message naming the key" \
  test "$(grep -c '^eqtune: error: .*optimize.algorithm.max_time_s' "$tmp/time.err")" -eq 1
check "max_time_s: nothing on stdout" test ! -s "$tmp/time.out"
# the serial run takes the limit
"$exe" optimize "$paper" "${small[@]}" --set optimize.algorithm.max_time_s=5 --format json >/dev/null 2>&1
check "max_time_s: accepted serially" test "$?" -eq 0

# a robust problem on stdin reaches rank 0 only: refused once, naming the rank
"${mpi[@]}" "$exe" tune - "${small[@]}" <"$paper" >"$tmp/stdin.out" 2>"$tmp/stdin.err"
rc=$?
check "stdin: exit 2 under mpirun ($rc: $(head -c 300 "$tmp/stdin.err"))" test "$rc" -eq 2
check "stdin: one message naming a rank" \
  test "$(grep -c '^eqtune: error: eqtune tune: rank [12] of 3' "$tmp/stdin.err")" -eq 1
check "stdin: nothing on stdout" test ! -s "$tmp/stdin.out"
# a missing file: one message, the serial status
"${mpi[@]}" "$exe" pareto "$src/no-such-problem.cfg" >"$tmp/bad.out" 2>"$tmp/bad.err"
rc=$?
check "missing file: exit 2 under mpirun ($rc)" test "$rc" -eq 2
check "missing file: one message" test "$(grep -c '^eqtune: error:' "$tmp/bad.err")" -eq 1

# Ctrl-C on one rank (the last one started): every rank stops after the same evaluation (no
# hang), rank 0 prints the best so far with "interrupted": true and exits 1
big=(--set optimize.robust=true --set scatter.samples=256 --set optimize.algorithm.max_evaluations=4000
     --max-work 100000 --format json --threads 1)
# the eqtune processes mpirun started (its children, read from /proc: no procps needed)
ranks_of() {
  local d stat comm rest ppid
  for d in /proc/[0-9]*; do
    stat=$(cat "$d/stat" 2>/dev/null) || continue
    comm=${stat#*(}
    comm=${comm%%)*}
    rest=${stat##*) }
    read -r _ ppid _ <<<"$rest"
    [ "$ppid" = "$1" ] && [ "$comm" = eqtune ] && echo "${d#/proc/}"
  done
}
"${mpi[@]}" "$exe" optimize "$paper" "${big[@]}" >"$tmp/int.out" 2>"$tmp/int.err" &
mpid=$!
child=""
for _ in $(seq 1 100); do # up to 10 s for the ranks to start
  child=$(ranks_of "$mpid" | sort -n | tail -n 1)
  [ -n "$child" ] && break
  sleep 0.1
done
sleep 2
[ -n "$child" ] && kill -INT "$child"
waited=0
while kill -0 "$mpid" 2>/dev/null && [ "$waited" -lt 600 ]; do
  sleep 0.1
  waited=$((waited + 1))
done
if kill -0 "$mpid" 2>/dev/null; then
  for r in $(ranks_of "$mpid"); do kill -KILL "$r"; done
  kill -KILL "$mpid"
  check "Ctrl-C on one rank: the job ends within 60 s" false
fi
wait "$mpid"
rc=$?
check "Ctrl-C on one rank: a rank was found to interrupt" test -n "$child"
check "Ctrl-C on one rank: exit 1 ($rc: $(head -c 300 "$tmp/int.err"))" test "$rc" -eq 1
check "Ctrl-C on one rank: the document says interrupted" grep -q '"interrupted": true' "$tmp/int.out"
check "Ctrl-C on one rank: one message" test "$(grep -c '^eqtune: error: .*interrupted' "$tmp/int.err")" -eq 1

t1=$(date +%s.%N)
awk -v a="$t0" -v b="$t1" 'BEGIN { printf "mpi robust search tests: %.1f s\n", b - a }'
mpi_finish
