# The tests, grouped by the module they test (docs/testing.md): tests/MODULE/ holds that
# module's C unit tests; tests/cli/ the command-line drivers (Python and shell) and the report
# writer's unit test; tests/repo/ the checks of the tree as a whole (module order, install);
# tests/python/ the Python binding's pytest suite; tests/common/ the shared C headers and the
# Python drivers' helper (eqtest.py); tests/data/ the reference data; tests/bench/ benchmarks
# (not tests); tests/fuzz/ the fuzz target.
#
# Every test prints "N passed, N failed" and exits non-zero on any failure. A test that cannot
# run here (a tool, a build option, python3 missing) exits 77, which ctest reports as "Skipped",
# never as "Passed". Every test carries its module as a label: `ctest -L optimizer`.
set(EQTUNE_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(EQTUNE_TEST_SKIP 77)

find_package(Python3 COMPONENTS Interpreter)
find_program(BASH_PROGRAM bash)

# the timeout (a hang must fail the test, not stall CI), the module label, and exit 77 = skipped
function(_eqtune_test_properties name module timeout)
  if(NOT timeout)
    set(timeout 300)
  endif()
  # the sanitizers make a run several times slower, and a loaded machine more so: a timeout is
  # a hang detector, not a speed limit
  if(EQTUNE_SANITIZE)
    math(EXPR timeout "${timeout} * 4")
  endif()
  set(labels ${module} ${ARGN})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${timeout} LABELS "${labels}"
                                          SKIP_RETURN_CODE ${EQTUNE_TEST_SKIP})
endfunction()

# a test that cannot run in this build: reported as skipped, with the reason in its output
function(eqtune_skipped_test module name reason)
  add_test(NAME ${name} COMMAND sh -c "echo \"SKIP: $0\"; exit ${EQTUNE_TEST_SKIP}" "${reason}")
  _eqtune_test_properties(${name} ${module} 10)
endfunction()

# A C unit test: tests/MODULE/NAME.c built against the library (and src/ for internal headers,
# tests/common for test_util.h), run as ctest NAME.
#   eqtune_c_test(MODULE NAME [SOURCES extra.c...] [LIBS lib...] [DEFINES D=V...]
#                 [TIMEOUT s] [LABELS label...])
function(eqtune_c_test module name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;DEFINES;LABELS" ${ARGN})
  add_executable(${name} ${module}/${name}.c ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src
                                             ${CMAKE_CURRENT_SOURCE_DIR}/common)
  # eqtune (eqtune_internal in a shared build)
  target_link_libraries(${name} PRIVATE ${EQTUNE_TEST_LIBRARY} ${T_LIBS})
  target_compile_definitions(${name} PRIVATE EQTUNE_TEST_DATA_DIR="${EQTUNE_TEST_DATA_DIR}"
                                             ${T_DEFINES})
  add_test(NAME ${name} COMMAND ${name})
  _eqtune_test_properties(${name} ${module} "${T_TIMEOUT}" ${T_LABELS})
endfunction()

# Another run of a C unit test's binary, with arguments:
#   eqtune_c_test_run(MODULE NAME BINARY [ARGS arg...] [TIMEOUT s] [LABELS label...])
function(eqtune_c_test_run module name binary)
  cmake_parse_arguments(T "" "TIMEOUT" "ARGS;LABELS" ${ARGN})
  add_test(NAME ${name} COMMAND ${binary} ${T_ARGS})
  _eqtune_test_properties(${name} ${module} "${T_TIMEOUT}" ${T_LABELS})
endfunction()

# A Python driver of the command: tests/MODULE/SCRIPT run as
# `python3 SCRIPT EQTUNE_BINARY SOURCE_DIR` (or ARGS instead of those two).
#   eqtune_python_test(MODULE NAME SCRIPT [ARGS arg...] [INTERPRETER python] [TIMEOUT s])
function(eqtune_python_test module name script)
  cmake_parse_arguments(T "" "TIMEOUT;INTERPRETER" "ARGS" ${ARGN})
  if(NOT T_ARGS)
    set(T_ARGS $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
  endif()
  if(NOT T_INTERPRETER)
    if(NOT Python3_Interpreter_FOUND)
      eqtune_skipped_test(${module} ${name} "python3 is not installed (scripts/setup)")
      return()
    endif()
    set(T_INTERPRETER ${Python3_EXECUTABLE})
  endif()
  add_test(NAME ${name} COMMAND ${T_INTERPRETER} ${CMAKE_CURRENT_SOURCE_DIR}/${module}/${script}
                                ${T_ARGS})
  _eqtune_test_properties(${name} ${module} "${T_TIMEOUT}")
endfunction()

# A shell test: tests/MODULE/SCRIPT run by bash with ARGS.
#   eqtune_shell_test(MODULE NAME SCRIPT [ARGS arg...] [TIMEOUT s] [ENVIRONMENT VAR=VALUE...])
function(eqtune_shell_test module name script)
  cmake_parse_arguments(T "" "TIMEOUT" "ARGS;ENVIRONMENT" ${ARGN})
  if(NOT BASH_PROGRAM)
    eqtune_skipped_test(${module} ${name} "bash is not installed")
    return()
  endif()
  add_test(NAME ${name} COMMAND ${BASH_PROGRAM} ${CMAKE_CURRENT_SOURCE_DIR}/${module}/${script}
                                ${T_ARGS})
  _eqtune_test_properties(${name} ${module} "${T_TIMEOUT}")
  if(T_ENVIRONMENT)
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "${T_ENVIRONMENT}")
  endif()
endfunction()

# ---- util ----
# shortest round-trip numbers: the fast formatter against the snprintf/strtod reference
eqtune_c_test(util test_format)
# the one parallel loop: every job once, the lowest failing index reported on any thread count
eqtune_c_test(util test_parallel)

# ---- model ----
eqtune_c_test(model test_model)
# mounts stated by stiffness or by frequency: closed form, the same model bit for bit
eqtune_c_test(model test_mounts)

# ---- solver ----
eqtune_c_test(solver test_solver)
# the fast envelope/frf paths against an independent slow evaluation (its oracle calls zgesv)
eqtune_c_test(solver test_solver_fast LIBS ${EQTUNE_LAPACK_LINK})
# the Green's-function solver against the finite-element model (src/fe)
eqtune_c_test(solver test_solver_vs_fe)

# ---- fe ----
eqtune_c_test(fe test_fe)

# ---- modes ----
# mode shapes, energy shares and labels (src/modes/shapes.c)
eqtune_c_test(modes test_mode_labels LIBS PkgConfig::LAPACKE)

# ---- envelope ----
eqtune_c_test(envelope test_envelope)
# the envelope's adaptive band scan against a fine grid
eqtune_c_test(envelope test_envelope_scan)

# ---- track and comfort (interface spec §4; cases in tests/data/comfort) ----
eqtune_c_test(track test_track)
eqtune_c_test(comfort test_comfort)

# ---- objective ----
eqtune_c_test(objective test_objective DEFINES SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# operating cases, scatter and robust values (interface spec §5)
eqtune_c_test(objective test_robust DEFINES SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# the evaluations shared out over processes (three threads here): the serial bits on each
find_package(Threads REQUIRED)
eqtune_c_test(objective test_robust_share LIBS Threads::Threads)

# ---- optimizer ----
# the design targets' grammar (optimize.variables, the scatter targets): every form, every refusal
eqtune_c_test(optimizer test_targets)
eqtune_c_test(optimizer test_constraints)
# service limits (interface spec §5): deflection, stroke, bending, prechecks, fixed points
eqtune_c_test(optimizer test_service_limits)
# the search against brute force
eqtune_c_test(optimizer test_optimizer)
# the "auto" search and the Pareto front (docs/search.md)
eqtune_c_test(optimizer test_search DEFINES EQTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# What a search of 3000 evaluations promises on the two 6-variable problems
# (problems/emu-trailer-layout.cfg, problems/metro-6var.cfg), over seeds 1-20: at least 14 within
# 0.2 % of the best known optimum, 16 within 1 %, all within 10 % (test_search.c, guard). 20 x 3000
# evaluations each, about a minute here ("long": far more under the sanitizers);
# `build/tests/test_search emu S0 S1` and `own 3000 S0 S1` measure more seeds (docs/search.md).
eqtune_c_test_run(optimizer test_search_emu test_search ARGS emu-guard TIMEOUT 1800 LABELS long)
eqtune_c_test_run(optimizer test_search_metro test_search ARGS metro-guard TIMEOUT 1800 LABELS long)
# the front for people: knee, even spread, peak-identity flags (fast)
eqtune_c_test(optimizer test_pareto_view)
eqtune_c_test(optimizer test_pareto DEFINES EQTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
              TIMEOUT 1200 LABELS long)

# ---- sweep ----
eqtune_c_test(sweep test_sweep)
if(EQTUNE_MPI)
  # mpirun -n 3 against the serial run of the same binary
  eqtune_shell_test(sweep mpi_sweep mpi_sweep_test.sh
                    ARGS $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR} ${MPIEXEC_EXECUTABLE})
  # eqtune robust under mpirun -n 3: the samples over the ranks, the serial bytes
  eqtune_shell_test(objective mpi_robust mpi_robust_test.sh
                    ARGS $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR} ${MPIEXEC_EXECUTABLE})
  # optimize, tune and pareto of a robust problem under mpirun -n 3: the serial bytes, Ctrl-C
  eqtune_shell_test(cli mpi_robust_search mpi_robust_search_test.sh TIMEOUT 600
                    ARGS $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR} ${MPIEXEC_EXECUTABLE})
else()
  eqtune_skipped_test(sweep mpi_sweep "mpirun's sweep needs an MPI build (-DEQTUNE_MPI=ON)")
  eqtune_skipped_test(objective mpi_robust "mpirun's robust needs an MPI build (-DEQTUNE_MPI=ON)")
  eqtune_skipped_test(cli mpi_robust_search "mpirun's robust searches need an MPI build (-DEQTUNE_MPI=ON)")
endif()

# ---- config (a hang in the reader must fail the test, not stall the run) ----
eqtune_c_test(config test_config TIMEOUT 60)
eqtune_c_test(config test_config_mutation TIMEOUT 60)

# ---- cli ----
# the --report writer (report*.c, the number formatting of output.c and the JSON writer of
# record.c are CLI sources, not library ones, so they are compiled into the test)
eqtune_c_test(cli test_report SOURCES ${EQTUNE_REPORT_SOURCES}
                                      ${PROJECT_SOURCE_DIR}/src/cli/output.c
                                      ${PROJECT_SOURCE_DIR}/src/cli/record.c)
# the command line against the shared reference cases (tests/data/reference)
eqtune_python_test(cli reference_cases reference_cases.py TIMEOUT 600
                   ARGS $<TARGET_FILE:eqtune_cli> ${EQTUNE_TEST_DATA_DIR}/reference)
# every command in every format, --output, --help, bad command lines and problem files
eqtune_python_test(cli cli cli_test.py TIMEOUT 600)
# pareto for people: the shown designs, the knee, --design, the marks, peak jumps, infeasible
eqtune_python_test(cli pareto_cli pareto_cli_test.py TIMEOUT 600)
# input mistakes: plausibility warnings, a length in mm, did you mean, keep-out around bogies
eqtune_python_test(cli input input_test.py TIMEOUT 600)
# examples/ are what the commands print today; every --help option is in docs/cli.md
eqtune_python_test(cli examples examples_test.py TIMEOUT 600)
# one number style and one set of column names, every record table of every shipped problem
eqtune_python_test(cli number_style number_style_test.py TIMEOUT 600)
# every command's CSV and JSON read back by standard parsers, targets with commas and blanks
eqtune_python_test(cli formats formats_test.py)
# impossible problems, SIGINT, unwritable destinations, peak warnings
eqtune_python_test(cli results results_test.py TIMEOUT 600)
# work limits up front, escaped user strings, algorithm names at their line
eqtune_python_test(cli limits limits_test.py)
# service limits and comfort through the command
eqtune_python_test(cli service_limits_cli service_limits_test.py TIMEOUT 600)
eqtune_python_test(cli comfort_cli comfort_cli_test.py)
eqtune_python_test(cli sweep_cli sweep_cli_test.py)
# the same search, the same bytes under BLAS and OpenMP environment variables
eqtune_python_test(cli determinism determinism_test.py TIMEOUT 600)
# the work estimates against the work, every shipped problem (a factor 4 allowed: a busy machine)
eqtune_python_test(cli work_estimate work_estimate_test.py TIMEOUT 900)
# modes --count beyond the solver's limit
eqtune_python_test(cli modes_count modes_count_test.py)
# --output FILE against links, devices, FIFOs, long names, signals (output.c)
eqtune_python_test(cli output output_test.py)
# tune and optimize: peak_max and the band-edge rule on problems/trailer-300kmh.cfg, the
# recommended range (--tolerance, on the acceleration for Sperling), bounds, the one-variable
# search's evaluations and optimum, the estimate of a long run (brute-force sweeps as reference)
eqtune_python_test(cli recommendation recommendation_test.py TIMEOUT 600)
# eqtune robust: every sample reproduced by eqtune peaks --set, the statistics against NumPy
# (/usr/bin/python3 with Debian's python3-numpy, scripts/setup; a missing NumPy fails the test)
eqtune_python_test(cli robust_cli robust_test.py INTERPRETER /usr/bin/python3)
# eqtune robust --report: band.csv against NumPy over eqtune envelope --set of every sample, bad DIR
eqtune_python_test(cli robust_report_cli robust_report_test.py INTERPRETER /usr/bin/python3)
# optimize.robust in optimize, tune, pareto, whatif, sweep: zero scatter and one case give the
# nominal documents bit for bit, a robust tune against a brute-force scan, threads, bad input
eqtune_python_test(cli robust_opt_cli robust_opt_test.py INTERPRETER /usr/bin/python3 TIMEOUT 600)
# --report DIR's index.html opened in headless Chromium (chromium: scripts/setup)
eqtune_python_test(cli report_html report_html_test.py TIMEOUT 900)
# the man page against the help texts (help2man, man-db: scripts/setup)
eqtune_shell_test(cli man_page man_test.sh ARGS $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR}
                  TIMEOUT 120)
# the paper's trends (examples/paper/check_trends.py) on coarse grids
if(Python3_Interpreter_FOUND)
  eqtune_shell_test(cli paper_trends ../../examples/paper/run-all.sh TIMEOUT 600
                    ARGS --quick --out ${CMAKE_CURRENT_BINARY_DIR}/paper-quick
                         $<TARGET_FILE:eqtune_cli>)
else()
  eqtune_skipped_test(cli paper_trends "python3 is not installed (scripts/setup)")
endif()

# ---- the tree as a whole ----
# the module order (docs/architecture.md), by includes and by calls (nm on the objects)
eqtune_python_test(repo module_order module_order.py ARGS ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
# files under 900 lines, functions under 120 but the named single algorithms (docs/architecture.md)
eqtune_python_test(repo sizes sizes_test.py ARGS ${PROJECT_SOURCE_DIR})
# the installed copy: cmake --install into a temporary prefix, examples/embed built against it
# with find_package and with pkg-config; for a shared build the exported symbols. The embedding
# program is built with the compiler of this build: a clang-built libeqtune.a carries clang's
# OpenMP runtime (libomp), which gcc cannot link.
if(NOT EQTUNE_SANITIZE)
  eqtune_shell_test(repo install install_test.sh ARGS ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                    ENVIRONMENT "CC=${CMAKE_C_COMPILER}")
else()
  eqtune_skipped_test(repo install
    "not in a sanitizer build (-DEQTUNE_SANITIZE=ON): the embedding example would have to link the sanitizer runtimes")
endif()

# ---- the Python binding (-DEQTUNE_PYTHON=ON; python/, docs/python.md): pytest against the
# command's JSON, the error kinds, Ctrl-C, threads ----
# (OPENBLAS_NUM_THREADS=1: the command runs OpenBLAS, when a shared build is on it, on one thread;
# the binding leaves the Python process's BLAS as the process set it, and OpenBLAS's threaded
# kernels round the LAPACK results (the modes) differently in the last bits)
if(EQTUNE_PYTHON)
  add_test(NAME python
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python)
  _eqtune_test_properties(python python 600)
  set_tests_properties(python PROPERTIES
    ENVIRONMENT "OPENBLAS_NUM_THREADS=1;PYTHONPATH=${PROJECT_BINARY_DIR}/python;EQTUNE_CLI=$<TARGET_FILE:eqtune_cli>;EQTUNE_SOURCE_DIR=${PROJECT_SOURCE_DIR};EQTUNE_BUILD_DIR=${PROJECT_BINARY_DIR};EQTUNE_PYTHON_INSTALL_DIR=${EQTUNE_PYTHON_INSTALL_DIR};EQTUNE_INSTALL_PREFIX=${CMAKE_INSTALL_PREFIX}")
  if(EQTUNE_SANITIZE)
    # python3 is not built with the sanitizers: their runtimes must be loaded first, and
    # Python does not free everything at exit (leak checking off)
    execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE _asan OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libubsan.so
                    OUTPUT_VARIABLE _ubsan OUTPUT_STRIP_TRAILING_WHITESPACE)
    set_property(TEST python APPEND PROPERTY ENVIRONMENT
                 "LD_PRELOAD=${_asan} ${_ubsan}" "ASAN_OPTIONS=detect_leaks=0"
                 "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
  endif()
else()
  eqtune_skipped_test(python python "the Python binding needs -DEQTUNE_PYTHON=ON (scripts/setup --with-python)")
endif()

# ---- benchmarks (not tests: run build/tests/bench/eqtune_bench*, docs/performance.md) ----
function(eqtune_bench name source)
  add_executable(${name} bench/${source})
  target_link_libraries(${name} PRIVATE ${EQTUNE_TEST_LIBRARY}) # the kernel switch is internal
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE EQTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ${ARGN})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/bench)
endfunction()
eqtune_bench(eqtune_bench bench.c)
eqtune_bench(eqtune_bench_comfort bench_comfort.c) # run from the repository root
eqtune_bench(eqtune_bench_robust bench_robust.c) # run from the repository root
eqtune_bench(eqtune_bench_robust_search bench_robust_search.c) # run from the repository root
eqtune_bench(eqtune_bench_sweep bench_sweep.c)
if(EQTUNE_MPI)
  # under mpirun -n N, from the repository root: a robust evaluation on rank 0 alone and shared
  eqtune_bench(eqtune_bench_robust_mpi bench_robust_mpi.c)
  target_link_libraries(eqtune_bench_robust_mpi PRIVATE MPI::MPI_C)
endif()
