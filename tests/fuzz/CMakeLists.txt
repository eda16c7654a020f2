# The libFuzzer target (EQTUNE_FUZZ=ON, clang): build/tests/fuzz/fuzz_problem. The seed corpus
# is made from the problem files already in the tree (problems/*.cfg, tests/data/**/*.cfg) by
# the fuzz_corpus target, into build/tests/fuzz/corpus; nothing is duplicated in git.
# docs/testing.md says how to run it.
add_executable(fuzz_problem fuzz_problem.c)
target_link_libraries(fuzz_problem PRIVATE eqtune)
target_link_options(fuzz_problem PRIVATE -fsanitize=fuzzer)

file(GLOB_RECURSE EQTUNE_FUZZ_SEEDS CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/problems/*.cfg ${PROJECT_SOURCE_DIR}/tests/data/*.cfg)
set(EQTUNE_FUZZ_CORPUS ${CMAKE_CURRENT_BINARY_DIR}/seeds)
add_custom_command(OUTPUT ${EQTUNE_FUZZ_CORPUS}/.stamp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${EQTUNE_FUZZ_CORPUS}
  COMMAND ${CMAKE_COMMAND} -DOUT=${EQTUNE_FUZZ_CORPUS} -DSRC=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/seed_corpus.cmake
  COMMAND ${CMAKE_COMMAND} -E touch ${EQTUNE_FUZZ_CORPUS}/.stamp
  DEPENDS ${EQTUNE_FUZZ_SEEDS} ${CMAKE_CURRENT_SOURCE_DIR}/seed_corpus.cmake
  COMMENT "fuzz seed corpus from problems/ and tests/data/")
add_custom_target(fuzz_corpus ALL DEPENDS ${EQTUNE_FUZZ_CORPUS}/.stamp)
