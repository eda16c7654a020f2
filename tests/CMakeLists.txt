# Every test is a program (or script) that prints "N passed, N failed" and exits non-zero on
# any failure. Data lives in tests/data (reference sets copied verbatim into the repository;
# nothing outside it is read).
set(EQTUNE_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

function(eqtune_unit_test name)
  add_executable(${name} ${name}.c ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${EQTUNE_TEST_LIBRARY}) # eqtune (eqtune_internal in a shared build)
  target_compile_definitions(${name} PRIVATE EQTUNE_TEST_DATA_DIR="${EQTUNE_TEST_DATA_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  # a hang must fail the test, not stall CI
  set_tests_properties(${name} PROPERTIES TIMEOUT 300)
endfunction()

# ---- library unit tests ----
eqtune_unit_test(test_model)
# mounts stated by stiffness or by frequency: closed form, the same model bit for bit
eqtune_unit_test(test_mounts)
eqtune_unit_test(test_solver)
# the fast envelope/frf paths against an independent slow evaluation
eqtune_unit_test(test_solver_fast)
target_link_libraries(test_solver_fast PRIVATE ${EQTUNE_LAPACK_LINK}) # its oracle calls zgesv
# shortest round-trip numbers: the fast formatter against the snprintf/strtod reference
eqtune_unit_test(test_format)
eqtune_unit_test(test_gf_fe)

# ---- the command line against the shared reference cases (tests/data/reference) ----
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME reference_cases
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/reference_cases.py
                   $<TARGET_FILE:eqtune_cli> ${EQTUNE_TEST_DATA_DIR}/reference)
  add_test(NAME cli
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.py
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(reference_cases cli PROPERTIES TIMEOUT 600)
  # pareto for people: the shown designs, the knee, --design, the marks, peak jumps, infeasible
  add_test(NAME pareto_cli
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/pareto_cli_test.py
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(pareto_cli PROPERTIES TIMEOUT 600)
  # input mistakes: plausibility warnings, a length in mm, did you mean, keep-out around bogies
  add_test(NAME input
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/input_test.py
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(input PROPERTIES TIMEOUT 600)
  # examples/ are what the commands print today; every --help option is in docs/cli.md
  add_test(NAME examples
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/examples_test.py
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(examples PROPERTIES TIMEOUT 600)
  # one number style and one set of column names, every record table of every shipped problem
  add_test(NAME number_style
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/number_style_test.py
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(number_style PROPERTIES TIMEOUT 600)
else()
  message(WARNING "python3 not found: the reference-case and CLI tests will not run")
endif()

# fe module
eqtune_unit_test(test_fe)

# envelope and objective modules
eqtune_unit_test(test_envelope)
eqtune_unit_test(test_objective)
target_compile_definitions(test_objective PRIVATE SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# the adaptive band scan against a fine grid
eqtune_unit_test(test_scan)

# ---- benchmark (not a test: run build/tests/bench/eqtune_bench) ----
add_executable(eqtune_bench bench/bench.c)
target_link_libraries(eqtune_bench PRIVATE ${EQTUNE_TEST_LIBRARY}) # the kernel switch is internal
target_include_directories(eqtune_bench PRIVATE ${PROJECT_SOURCE_DIR}/src) # the kernel switch
set_target_properties(eqtune_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/bench)

# config module
eqtune_unit_test(test_config)
eqtune_unit_test(test_config_mutation)
# A hang in the reader must fail the test, not stall the run.
set_tests_properties(test_config test_config_mutation PROPERTIES TIMEOUT 60)

# optimizer constraints
eqtune_unit_test(test_constraints)

# optimizer (the search against brute force)
eqtune_unit_test(test_optimizer)

# report module (report.c and the number formatting it borrows from output.c are CLI sources,
# not library ones, so they are compiled into the test)
eqtune_unit_test(test_report ${PROJECT_SOURCE_DIR}/src/cli/report.c ${PROJECT_SOURCE_DIR}/src/cli/output.c)

# sweep
eqtune_unit_test(test_sweep)
if(Python3_Interpreter_FOUND)
  add_test(NAME sweep_cli
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/sweep_cli_test.py
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(sweep_cli PROPERTIES TIMEOUT 300)
endif()
# benchmark (not a test: run build/tests/bench/eqtune_bench_comfort from the repository root)
add_executable(eqtune_bench_comfort bench/bench_comfort.c)
target_link_libraries(eqtune_bench_comfort PRIVATE ${EQTUNE_TEST_LIBRARY})
set_target_properties(eqtune_bench_comfort PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/bench)

# benchmark (not a test: run build/tests/bench/eqtune_bench_sweep)
add_executable(eqtune_bench_sweep bench/bench_sweep.c)
target_link_libraries(eqtune_bench_sweep PRIVATE ${EQTUNE_TEST_LIBRARY})
target_compile_definitions(eqtune_bench_sweep PRIVATE EQTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(eqtune_bench_sweep PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/bench)

# mpi
if(EQTUNE_MPI)
  # mpirun -n 3 against the serial run of the same binary (tests/mpi_sweep_test.sh)
  find_program(BASH_PROGRAM bash REQUIRED)
  add_test(NAME mpi_sweep
           COMMAND ${BASH_PROGRAM} ${CMAKE_CURRENT_SOURCE_DIR}/mpi_sweep_test.sh
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR} ${MPIEXEC_EXECUTABLE})
  set_tests_properties(mpi_sweep PROPERTIES TIMEOUT 300)
endif()

# the paper's trends (examples/paper/check_trends.py) on coarse grids
if(Python3_Interpreter_FOUND)
  add_test(NAME paper_trends
           COMMAND bash ${PROJECT_SOURCE_DIR}/examples/paper/run-all.sh --quick
                   --out ${CMAKE_CURRENT_BINARY_DIR}/paper-quick $<TARGET_FILE:eqtune_cli>)
  set_tests_properties(paper_trends PROPERTIES TIMEOUT 600)
endif()

# the module order (docs/architecture.md), by includes and by calls (nm on the objects)
if(Python3_Interpreter_FOUND)
  add_test(NAME module_order
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/module_order.py
                   ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
endif()

# every command's CSV and JSON read back by standard parsers, targets with commas and blanks
if(Python3_Interpreter_FOUND)
  add_test(NAME formats
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/formats_test.py
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(formats PROPERTIES TIMEOUT 300)
endif()

# impossible problems, SIGINT, unwritable destinations, peak warnings (CLI)
if(Python3_Interpreter_FOUND)
  add_test(NAME results
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/results_test.py
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(results PROPERTIES TIMEOUT 600)
endif()

# mode shapes, energy shares and labels (src/modes/shapes.c)
eqtune_unit_test(test_mode_labels)
target_link_libraries(test_mode_labels PRIVATE PkgConfig::LAPACKE)

# work limits up front, escaped user strings, algorithm names at their line
if(Python3_Interpreter_FOUND)
  add_test(NAME limits
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/limits_test.py
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
endif()

# track spectra and ride comfort (interface spec §4; cases in tests/data/comfort)
eqtune_unit_test(test_track)
eqtune_unit_test(test_comfort)
# service limits (interface spec §5): deflection, stroke, bending, prechecks, fixed points
eqtune_unit_test(test_service_limits)
if(Python3_Interpreter_FOUND)
  add_test(NAME service_limits_cli
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/service_limits_test.py
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(service_limits_cli PROPERTIES TIMEOUT 600)
endif()
if(Python3_Interpreter_FOUND)
  add_test(NAME comfort_cli
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/comfort_cli_test.py
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(comfort_cli PROPERTIES TIMEOUT 300)
endif()

# the "auto" search and the Pareto front (docs/search.md)
eqtune_unit_test(test_search)
target_compile_definitions(test_search PRIVATE EQTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The ctests below are what a search of 3000 evaluations promises on the two 6-variable problems
# (problems/emu-trailer-layout.cfg, problems/metro-6var.cfg), over seeds 1-20: at least 14 within
# 0.2 % of the best known optimum, 16 within 1 %, all within 10 % (test_search.c, guard). 20 x 3000
# evaluations each, about a minute here ("long": far more under the sanitizers);
# `build/tests/test_search emu S0 S1` and `own 3000 S0 S1` measure more seeds (docs/search.md).
add_test(NAME test_search_emu COMMAND test_search emu-guard)
add_test(NAME test_search_metro COMMAND test_search metro-guard)
set_tests_properties(test_search_emu test_search_metro PROPERTIES TIMEOUT 1800 LABELS long)
# the same search, the same bytes under BLAS and OpenMP environment variables
if(Python3_Interpreter_FOUND)
  add_test(NAME determinism
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/determinism_test.py
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(determinism PROPERTIES TIMEOUT 600)
  # the work estimates against the work, every shipped problem (a factor 4 allowed: a busy machine)
  add_test(NAME work_estimate
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/work_estimate_test.py
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(work_estimate PROPERTIES TIMEOUT 900)
endif()
# the front for people: knee, even spread, peak-identity flags (fast)
eqtune_unit_test(test_pareto_view)
eqtune_unit_test(test_pareto)
target_compile_definitions(test_pareto PRIVATE EQTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_tests_properties(test_pareto PROPERTIES TIMEOUT 1200 LABELS long)

# the installed copy: cmake --install into a temporary prefix, examples/embed built
# against it with find_package and with pkg-config; for a shared build the exported symbols
# (not in a sanitizer build: the example would have to link the sanitizer runtimes too)
find_program(BASH_FOR_INSTALL_TEST bash)
if(BASH_FOR_INSTALL_TEST AND NOT EQTUNE_SANITIZE)
  add_test(NAME install
           COMMAND ${BASH_FOR_INSTALL_TEST} ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh
                   ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  # the embedding program is built with the compiler of this build: a clang-built libeqtune.a
  # carries clang's OpenMP runtime (libomp), which gcc cannot link
  set_tests_properties(install PROPERTIES TIMEOUT 300 ENVIRONMENT "CC=${CMAKE_C_COMPILER}")
endif()

# the man page against the help texts (skipped without help2man/man: apt-get install help2man man-db)
if(BASH_FOR_INSTALL_TEST)
  add_test(NAME man_page
           COMMAND ${BASH_FOR_INSTALL_TEST} ${CMAKE_CURRENT_SOURCE_DIR}/man_test.sh
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(man_page PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()

# --report DIR's index.html opened in headless Chromium (skipped without it: apt-get install chromium)
if(Python3_Interpreter_FOUND)
  add_test(NAME report_html
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/report_html_test.py
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(report_html PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
endif()

# modes --count beyond the solver's limit
if(Python3_Interpreter_FOUND)
  add_test(NAME modes_count
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/modes_count_test.py
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(modes_count PROPERTIES TIMEOUT 300)
endif()

# --output FILE against links, devices, FIFOs, long names, signals (output.c)
if(Python3_Interpreter_FOUND)
  add_test(NAME output
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/output_test.py
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(output PROPERTIES TIMEOUT 300)
endif()

# operating cases, scatter and robust values (interface spec §5)
eqtune_unit_test(test_robust)
target_compile_definitions(test_robust PRIVATE SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# eqtune robust: every sample reproduced by eqtune peaks --set, the statistics against NumPy
# (/usr/bin/python3 with Debian's python3-numpy, scripts/setup; a missing NumPy fails the test)
add_test(NAME robust_cli
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/robust_test.py
                 $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(robust_cli PROPERTIES TIMEOUT 300)
# optimize.robust in optimize, tune, pareto, whatif, sweep: zero scatter and one case give the
# nominal documents bit for bit, a robust tune against a brute-force scan, threads, bad input
add_test(NAME robust_opt_cli
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/robust_opt_test.py
                 $<TARGET_FILE:eqtune_cli>)
set_tests_properties(robust_opt_cli PROPERTIES TIMEOUT 600)
# ---- the Python binding (-DEQTUNE_PYTHON=ON; python/, docs/python.md): pytest against the
# command's JSON, the error kinds, Ctrl-C, threads ----
# (OPENBLAS_NUM_THREADS=1: the command runs OpenBLAS, when a shared build is on it, on one thread;
# the binding leaves the Python process's BLAS as the process set it, and OpenBLAS's threaded
# kernels round the LAPACK results (the modes) differently in the last bits)
if(EQTUNE_PYTHON)
  add_test(NAME python
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python PROPERTIES
    ENVIRONMENT "OPENBLAS_NUM_THREADS=1;PYTHONPATH=${PROJECT_BINARY_DIR}/python;EQTUNE_CLI=$<TARGET_FILE:eqtune_cli>;EQTUNE_SOURCE_DIR=${PROJECT_SOURCE_DIR};EQTUNE_BUILD_DIR=${PROJECT_BINARY_DIR};EQTUNE_PYTHON_INSTALL_DIR=${EQTUNE_PYTHON_INSTALL_DIR};EQTUNE_INSTALL_PREFIX=${CMAKE_INSTALL_PREFIX}"
    TIMEOUT 600)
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
endif()

# tune and optimize: peak_max and the band-edge rule on problems/trailer-300kmh.cfg, the
# recommended range (--tolerance, on the acceleration for Sperling), bounds, the one-variable
# search's evaluations and optimum, the estimate of a long run (brute-force sweeps as reference)
if(Python3_FOUND)
  add_test(NAME recommendation
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/recommendation_test.py
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(recommendation PROPERTIES TIMEOUT 600)
endif()
