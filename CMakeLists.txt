cmake_minimum_required(VERSION 3.25)
project(eqtune VERSION 0.1.0 LANGUAGES C)
include(GNUInstallDirs)
# Static by default; -DBUILD_SHARED_LIBS=ON builds libeqtune.so.1 (public API only exported).
option(BUILD_SHARED_LIBS "Build libeqtune as a shared library" OFF)
# The shared library's ABI version, its SONAME libeqtune.so.N: raised whenever the layout of a
# public struct or the signature of a public function changes, apart from the project version
# (0.x, whose major number cannot say so).
set(EQTUNE_SOVERSION 1)
# The Python binding (python/, docs/python.md) loads libeqtune.so: it implies the shared library.
option(EQTUNE_PYTHON "Build the Python package eqtune (needs python3-cffi, python3-numpy, python3-dev)" OFF)
if(EQTUNE_PYTHON)
  set(BUILD_SHARED_LIBS ON)
  # before any find_package(Python3): the interpreter that has cffi and numpy (Debian's)
  include(cmake/EqtunePython.cmake)
endif()

# A plain `cmake -S . -B build` gives an optimised build: users run the tool, not a debugger.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)

option(EQTUNE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(EQTUNE_CLONES "Compile the per-frequency solver code for AVX2 as well (GCC, x86-64)" ON)
if(NOT EQTUNE_CLONES)
  add_compile_definitions(EQTUNE_NO_CLONES)
endif()
option(EQTUNE_BUILD_TESTS "Build the test programs" ON)

add_compile_options(-Wall -Wextra)
# Keep a*b+c as written: results must not depend on whether the compiler fuses them
# (same reason as NLopt's -ffp-contract=off); the reference tests compare to 1e-6 anyway.
add_compile_options(-ffp-contract=off)
# C11's CMPLX: glibc's <complex.h> has it for GCC only (clang sees an undeclared function).
include(CheckCSourceCompiles)
check_c_source_compiles("#include <complex.h>
#ifndef CMPLX
#error no CMPLX
#endif
int main(void) { return 0; }" EQTUNE_HAVE_CMPLX)
if(NOT EQTUNE_HAVE_CMPLX)
  add_compile_options(-include ${PROJECT_SOURCE_DIR}/cmake/cmplx_compat.h)
endif()

if(EQTUNE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# The fuzz target (tests/fuzz, docs/testing.md): clang's libFuzzer with ASan + UBSan. Every
# source gets the sanitizers and the fuzzer's coverage instrumentation (fuzzer-no-link); only
# the target itself links libFuzzer's main.
option(EQTUNE_FUZZ "Build the libFuzzer target tests/fuzz/fuzz_problem (clang only)" OFF)
if(EQTUNE_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "EQTUNE_FUZZ=ON needs clang (libFuzzer): configure with CC=clang "
                        "(apt-get install clang libclang-rt-14-dev)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- dependencies: Debian -dev packages, found through pkg-config -------------------------
find_package(PkgConfig)
if(NOT PKG_CONFIG_FOUND)
  message(FATAL_ERROR "pkg-config not found: install it with `apt-get install pkg-config`")
endif()

function(eqtune_require_pkg var module debian_package)
  pkg_check_modules(${var} IMPORTED_TARGET ${module})
  if(NOT ${var}_FOUND)
    message(FATAL_ERROR "eqtune needs ${module}: install it with `apt-get install ${debian_package}`")
  endif()
endfunction()

eqtune_require_pkg(LAPACKE lapacke liblapacke-dev)

# Start-up and the same answers on every machine: the shared LAPACK pulls in BLAS, libgfortran,
# libquadmath, libtmglib and, when the machine's BLAS alternative is OpenBLAS, its thread pool
# (3 ms of a 5 ms run before main), and OpenBLAS's results depend on its CPU kernel and thread
# count. eqtune needs LAPACK only for systems above 16 attachments, the mode shapes and the FE
# model, where the reference BLAS is ample, so by default it links the static archives of
# Debian's reference implementation by path (liblapacke.a; lapack/liblapack.a and
# blas/libblas.a, which stay the reference ones when an OpenBLAS package makes itself the
# system's libblas/liblapack; libgfortran.a, libquadmath.a from gcc). The machine's BLAS
# alternative is then not used. Falls back to the system's archives (a non-Debian layout), and
# to the shared libraries when an archive is missing.
option(EQTUNE_STATIC_LAPACK "Link the reference LAPACKE/LAPACK/BLAS and libgfortran statically (faster start-up, the same results whatever the system's BLAS)" ON)
set(EQTUNE_LAPACK_LINK PkgConfig::LAPACKE)
# A shared libeqtune links the shared LAPACK: Debian's static archives are not built as
# position-independent code.
if(EQTUNE_STATIC_LAPACK AND NOT BUILD_SHARED_LIBS)
  find_library(EQTUNE_LAPACKE_A NAMES liblapacke.a HINTS ${LAPACKE_LIBRARY_DIRS})
  # the reference archives first, by path: no default path may find the alternatives' links
  set(_eqtune_ref_dirs)
  foreach(dir ${LAPACKE_LIBRARY_DIRS} ${CMAKE_LIBRARY_ARCHITECTURE_DIRS} /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE})
    list(APPEND _eqtune_ref_dirs ${dir}/lapack ${dir}/blas)
  endforeach()
  find_library(EQTUNE_REFERENCE_LAPACK_A NAMES liblapack.a PATHS ${_eqtune_ref_dirs} NO_DEFAULT_PATH)
  find_library(EQTUNE_REFERENCE_LAPACK_A NAMES liblapack.a HINTS ${LAPACKE_LIBRARY_DIRS})
  find_library(EQTUNE_REFERENCE_BLAS_A NAMES libblas.a PATHS ${_eqtune_ref_dirs} NO_DEFAULT_PATH)
  find_library(EQTUNE_REFERENCE_BLAS_A NAMES libblas.a HINTS ${LAPACKE_LIBRARY_DIRS})
  foreach(lib gfortran quadmath)
    execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=lib${lib}.a
                    OUTPUT_VARIABLE EQTUNE_${lib}_A OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(NOT IS_ABSOLUTE "${EQTUNE_${lib}_A}" OR NOT EXISTS "${EQTUNE_${lib}_A}")
      set(EQTUNE_${lib}_A "")
    endif()
  endforeach()
  if(EQTUNE_LAPACKE_A AND EQTUNE_REFERENCE_LAPACK_A AND EQTUNE_REFERENCE_BLAS_A AND EQTUNE_gfortran_A AND EQTUNE_quadmath_A)
    add_library(eqtune_lapack_static INTERFACE)
    target_include_directories(eqtune_lapack_static INTERFACE ${LAPACKE_INCLUDE_DIRS})
    target_link_libraries(eqtune_lapack_static INTERFACE ${EQTUNE_LAPACKE_A} ${EQTUNE_REFERENCE_LAPACK_A}
                          ${EQTUNE_REFERENCE_BLAS_A} ${EQTUNE_gfortran_A} ${EQTUNE_quadmath_A} m)
    set(EQTUNE_LAPACK_LINK eqtune_lapack_static)
    message(STATUS "eqtune: LAPACK, BLAS and libgfortran linked statically (${EQTUNE_REFERENCE_LAPACK_A}, ${EQTUNE_REFERENCE_BLAS_A})")
  else()
    message(STATUS "eqtune: static LAPACK/BLAS/libgfortran not found: linking the shared ones")
  endif()
endif()
# Only the libraries a program uses are loaded (libtmglib comes with lapacke's pkg-config).
add_link_options(LINKER:--as-needed)
eqtune_require_pkg(LIBCONFIG libconfig libconfig-dev)
eqtune_require_pkg(NLOPT nlopt libnlopt-dev)

find_library(MATH_LIBRARY m REQUIRED)

# ---- the library -----------------------------------------------------------------------------
add_library(eqtune
  src/error/error.c
  src/util/format.c
  src/util/names.c
  src/util/parallel.c
  src/util/sort.c
  src/model/model.c
  src/model/plausibility.c
  src/solver/green.c
  src/solver/solver.c
  src/modes/modes.c
  src/modes/shapes.c
  src/modes/absorber.c
  src/fe/fe_mesh.c
  src/fe/fe_frf.c
  src/fe/fe_modes.c
  src/envelope/analysis.c
  src/envelope/envelope.c
  src/envelope/peaks.c
  src/track/track.c
  src/comfort/comfort.c
  src/comfort/quadrature.c
  src/objective/objective.c
  src/objective/robust.c
  src/optimizer/design.c
  src/optimizer/constraints.c
  src/optimizer/constraints_precheck.c
  src/optimizer/optimizer.c
  src/optimizer/search.c
  src/optimizer/search_auto.c
  src/optimizer/search_de.c
  src/optimizer/search_local.c
  src/optimizer/search_multistart.c
  src/optimizer/search_1d.c
  src/optimizer/search_cma.c
  src/optimizer/search_hop.c
  src/optimizer/outcome.c
  src/optimizer/search_restarts.c
  src/optimizer/pareto.c
  src/optimizer/tune.c
  src/sweep/sweep.c
  src/config/source.c
  src/config/reader.c
  src/config/vehicle.c
  src/config/optimize_section.c
  src/config/robust_section.c
  src/config/robust_objective.c
  src/config/comfort_section.c
  src/config/problem.c
  src/config/overrides.c
)
target_include_directories(eqtune
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_SOURCE_DIR}/src)
# LAPACK: the static archives in this build tree (start-up, docs/performance.md); an installed
# eqtune names the shared pkg-config target instead, which eqtuneConfig.cmake re-creates.
target_link_libraries(eqtune PRIVATE $<BUILD_INTERFACE:${EQTUNE_LAPACK_LINK}>
                                     $<INSTALL_INTERFACE:PkgConfig::LAPACKE>
                                     PkgConfig::LIBCONFIG PkgConfig::NLOPT PUBLIC m)
target_compile_definitions(eqtune PRIVATE EQTUNE_VERSION_STRING="${PROJECT_VERSION}")
# The solver's complex arithmetic runs millions of times per study; the C99 Annex G NaN/Inf
# recovery of complex multiply/divide is not needed there (all values are finite and, with
# kappa*L <= 300, far from overflow/underflow) and costs a library call per operation.
# GCC spells this -fcx-limited-range; clang 14 has no such option (newer clangs accept it), so
# it is used only where the compiler takes it: without it the results agree to rounding (the
# last bits may differ: CI compares bytes within one build only), only slower.
include(CheckCCompilerFlag)
check_c_compiler_flag(-fcx-limited-range EQTUNE_HAVE_CX_LIMITED_RANGE)
if(EQTUNE_HAVE_CX_LIMITED_RANGE)
  set_source_files_properties(src/solver/green.c src/solver/solver.c src/modes/modes.c
    PROPERTIES COMPILE_OPTIONS "-fcx-limited-range")
endif()

# Threads for sweeps (src/sweep/sweep.c, issue 4). Without OpenMP the library builds all the
# same and `eqtune sweep --threads N` runs on one thread (docs/cli.md).
option(EQTUNE_OPENMP "Run sweeps on OpenMP threads when OpenMP is found" ON)
if(EQTUNE_OPENMP)
  find_package(OpenMP COMPONENTS C)
endif()
if(OpenMP_C_FOUND)
  target_link_libraries(eqtune PRIVATE OpenMP::OpenMP_C)
else()
  message(STATUS "eqtune: building without OpenMP: sweeps run on one thread")
endif()

# ---- the command -----------------------------------------------------------------------------
# --report DIR (also compiled into tests/test_report)
set(EQTUNE_REPORT_SOURCES
  ${PROJECT_SOURCE_DIR}/src/cli/report.c
  ${PROJECT_SOURCE_DIR}/src/cli/report_envelope.c
  ${PROJECT_SOURCE_DIR}/src/cli/report_files.c
  ${PROJECT_SOURCE_DIR}/src/cli/report_html.c
  ${PROJECT_SOURCE_DIR}/src/cli/report_layout.c
  ${PROJECT_SOURCE_DIR}/src/cli/report_pareto.c
  ${PROJECT_SOURCE_DIR}/src/cli/report_result.c
  ${PROJECT_SOURCE_DIR}/src/cli/report_robust.c
  ${PROJECT_SOURCE_DIR}/src/cli/report_svg.c
)
add_executable(eqtune_cli
  src/cli/main.c
  src/cli/output.c
  src/cli/record.c
  ${EQTUNE_REPORT_SOURCES}
  src/cli/session.c
  src/cli/options.c
  src/cli/band_edge.c
  src/cli/commands.c
  src/cli/frf_cmd.c
  src/cli/envelope_cmd.c
  src/cli/peaks_cmd.c
  src/cli/modes_cmd.c
  src/cli/opt_common.c
  src/cli/opt_emit.c
  src/cli/fixed_point.c
  src/cli/optimize_cmd.c
  src/cli/tune_cmd.c
  src/cli/pareto_cmd.c
  src/cli/whatif_cmd.c
  src/cli/sweep_cmd.c
  src/cli/comfort_cmd.c
  src/cli/robust_cmd.c
  src/cli/robust_block.c
  src/cli/mpi_support.c
)
set_target_properties(eqtune_cli PROPERTIES OUTPUT_NAME eqtune)
target_include_directories(eqtune_cli PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(eqtune_cli PRIVATE eqtune)

# Sweeps over many machines (issue 4): `mpirun -n N eqtune sweep ...` splits the grid over the
# ranks (docs/cli.md, MPI). Only the command links MPI; the library stays MPI-free.
option(EQTUNE_MPI "Build eqtune sweep for mpirun (needs an MPI: Open MPI from Debian)" OFF)
if(EQTUNE_MPI)
  find_package(MPI COMPONENTS C)
  if(NOT MPI_C_FOUND)
    message(FATAL_ERROR "EQTUNE_MPI=ON needs MPI for C: install it with "
                        "`apt-get install libopenmpi-dev openmpi-bin`")
  endif()
  target_link_libraries(eqtune_cli PRIVATE MPI::MPI_C)
  target_compile_definitions(eqtune_cli PRIVATE EQTUNE_HAVE_MPI)
endif()

# ---- version.h, shared-library exports, install, eqtune.pc, eqtuneConfig.cmake -----------------
include(cmake/EqtuneInstall.cmake)

if(EQTUNE_PYTHON)
  add_subdirectory(python)
endif()

if(EQTUNE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(EQTUNE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
