# What the mpirun tests share (tests/sweep/mpi_sweep_test.sh, tests/objective/mpi_robust_test.sh),
# sourced after setting exe (the eqtune binary) and mpiexec:
#   mpi        the 3-rank command prefix: "${mpi[@]}" "$exe" ARGS...
#   tmp        a private directory, removed at exit
#   check DESCRIPTION COMMAND...    one check: passes when the command succeeds
#   same NAME ARGS...               the serial run and the 3-rank run: exit status 0, output not
#                                   empty, the same stdout byte for byte (and the same stderr when
#                                   same_stderr=1)
#   mpi_finish                      prints "N passed, N failed"; the exit status
# mpirun as root (CI containers) needs both the flag and, for Open MPI 4, these variables
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpi=("$mpiexec" --allow-run-as-root --oversubscribe -n 3)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/eqtune-mpi-XXXXXX")
trap 'rm -rf "$tmp"' EXIT
passed=0
failed=0
same_stderr=${same_stderr:-0}
# Under LeakSanitizer (an EQTUNE_SANITIZE build), the allocations Open MPI never frees (inside
# MPI_Init/MPI_Finalize) are not eqtune's leaks: suppress leaks allocated inside MPI. That needs
# whole stacks (slow unwinding) and its plugins still loaded when the leaks are symbolised.
# Without sanitizers these settings change nothing.
printf 'leak:%s\n' libmpi.so libopen-pal.so libopen-rte.so libpmix.so libevent libhwloc mca_ \
  >"$tmp/lsan.supp"
export LSAN_OPTIONS="${LSAN_OPTIONS:+$LSAN_OPTIONS:}suppressions=$tmp/lsan.supp:print_suppressions=0"
export LSAN_OPTIONS="$LSAN_OPTIONS:fast_unwind_on_malloc=0"
export OMPI_MCA_mca_base_component_disable_dlclose=1

check() {
  local what=$1
  shift
  if "$@"; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1))
    echo "FAIL $what"
  fi
}

same() {
  local name=$1
  shift
  "$exe" "$@" >"$tmp/$name.serial" 2>"$tmp/$name.serial.err"
  local rs=$?
  "${mpi[@]}" "$exe" "$@" >"$tmp/$name.mpi" 2>"$tmp/$name.mpi.err"
  local rm=$?
  check "$name: serial exit 0 ($rs: $(head -c 300 "$tmp/$name.serial.err"))" test "$rs" -eq 0
  check "$name: mpirun exit 0 ($rm: $(head -c 300 "$tmp/$name.mpi.err"))" test "$rm" -eq 0
  check "$name: output not empty" test -s "$tmp/$name.serial"
  check "$name: mpirun output = serial output, byte for byte" cmp -s "$tmp/$name.serial" "$tmp/$name.mpi"
  if [ "$same_stderr" -eq 1 ]; then
    check "$name: mpirun stderr = serial stderr" cmp -s "$tmp/$name.serial.err" "$tmp/$name.mpi.err"
  fi
}

mpi_finish() {
  echo "$passed passed, $failed failed"
  [ "$failed" -eq 0 ]
}
