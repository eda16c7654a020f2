# Every test is a program (or script) that prints "N passed, N failed" and exits non-zero on
# any failure. Data lives in tests/data (copied from ../shared; nothing outside the repository
# is read).
set(EQTUNE_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

function(eqtune_unit_test name)
  add_executable(${name} ${name}.c ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE eqtune)
  target_compile_definitions(${name} PRIVATE EQTUNE_TEST_DATA_DIR="${EQTUNE_TEST_DATA_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  # a hang must fail the test, not stall CI
  set_tests_properties(${name} PROPERTIES TIMEOUT 300)
endfunction()

# ---- library unit tests ----
eqtune_unit_test(test_model)
eqtune_unit_test(test_solver)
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
else()
  message(WARNING "python3 not found: the reference-case and CLI tests will not run")
endif()

# fe module
eqtune_unit_test(test_fe)

# ---- benchmark (not a test: run build/tests/bench/eqtune_bench) ----
add_executable(eqtune_bench bench/bench.c)
target_link_libraries(eqtune_bench PRIVATE eqtune)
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
# benchmark (not a test: run build/tests/bench/eqtune_bench_sweep)
add_executable(eqtune_bench_sweep bench/bench_sweep.c)
target_link_libraries(eqtune_bench_sweep PRIVATE eqtune)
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

# modes --count beyond the solver's limit (issue 13 item 4)
if(Python3_Interpreter_FOUND)
  add_test(NAME modes_count
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/modes_count_test.py
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(modes_count PROPERTIES TIMEOUT 300)
endif()

# --output FILE against links, devices, FIFOs, long names, signals (issue 13 item 1, output.c)
if(Python3_Interpreter_FOUND)
  add_test(NAME output
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/output_test.py
                   $<TARGET_FILE:eqtune_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(output PROPERTIES TIMEOUT 300)
endif()
