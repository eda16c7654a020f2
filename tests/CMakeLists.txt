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
endfunction()

# ---- library unit tests ----
eqtune_unit_test(test_model)
# (solver, envelope, fe, config tests are added below as their modules land)
