# eqtune: version header, shared-library exports, and installation (issue 12).
#   cmake --install build --prefix PREFIX
# installs include/eqtune/*.h (with the generated version.h and the umbrella eqtune.h),
# libeqtune (.a, or libeqtune.so.1 with -DBUILD_SHARED_LIBS=ON), bin/eqtune, the man page,
# lib/pkgconfig/eqtune.pc and lib/cmake/eqtune/eqtuneConfig.cmake (target eqtune::eqtune).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# ---- include/eqtune/version.h from project(VERSION), in the build tree --------------------
configure_file(${PROJECT_SOURCE_DIR}/include/eqtune/version.h.in
               ${PROJECT_BINARY_DIR}/include/eqtune/version.h @ONLY)

# ---- shared library: versioned SONAME, only the public API exported --------------------------
# The linker version script lists every function declared in include/eqtune/*.h; it is
# regenerated at build time whenever a public header changes (cmake/eqtune_version_script.cmake),
# so a function added to a public header is exported with no other change, and internal
# functions (named eqt_*) stay local.
set_target_properties(eqtune PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${EQTUNE_SOVERSION}
  EXPORT_NAME eqtune)
file(GLOB EQTUNE_PUBLIC_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/eqtune/*.h)
list(APPEND EQTUNE_PUBLIC_HEADERS ${PROJECT_BINARY_DIR}/include/eqtune/version.h)
get_target_property(_eqtune_type eqtune TYPE)
if(_eqtune_type STREQUAL "SHARED_LIBRARY")
  set(EQTUNE_VERSION_SCRIPT ${PROJECT_BINARY_DIR}/eqtune.map)
  add_custom_command(
    OUTPUT ${EQTUNE_VERSION_SCRIPT}
    COMMAND ${CMAKE_COMMAND} "-DHEADERS=${EQTUNE_PUBLIC_HEADERS}" -DOUTPUT=${EQTUNE_VERSION_SCRIPT}
            -P ${PROJECT_SOURCE_DIR}/cmake/eqtune_version_script.cmake
    DEPENDS ${EQTUNE_PUBLIC_HEADERS} ${PROJECT_SOURCE_DIR}/cmake/eqtune_version_script.cmake
    COMMENT "Generating eqtune.map (exports: the functions of include/eqtune/*.h)"
    VERBATIM)
  add_custom_target(eqtune_version_script DEPENDS ${EQTUNE_VERSION_SCRIPT})
  add_dependencies(eqtune eqtune_version_script)
  target_link_options(eqtune PRIVATE "LINKER:--version-script=${EQTUNE_VERSION_SCRIPT}"
                                     "LINKER:--no-undefined")
  set_property(TARGET eqtune APPEND PROPERTY LINK_DEPENDS ${EQTUNE_VERSION_SCRIPT})

  # The command and the tests use a few internal helpers that the shared library does not
  # export: the command compiles the number formatting (src/util/format.c), the nearest
  # names (src/util/names.c) and the sort (src/util/sort.c) itself; the unit
  # tests, which test internals, link a static copy of the library (eqtune_internal, built
  # only for them).
  target_sources(eqtune_cli PRIVATE ${PROJECT_SOURCE_DIR}/src/util/format.c
                                    ${PROJECT_SOURCE_DIR}/src/util/names.c
                                    ${PROJECT_SOURCE_DIR}/src/util/sort.c)
  # the installed command finds the installed library wherever the prefix is
  set_target_properties(eqtune_cli PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
  get_target_property(_eqtune_sources eqtune SOURCES)
  add_library(eqtune_internal STATIC EXCLUDE_FROM_ALL ${_eqtune_sources})
  foreach(_p INCLUDE_DIRECTORIES INTERFACE_INCLUDE_DIRECTORIES COMPILE_DEFINITIONS
             LINK_LIBRARIES)
    get_target_property(_v eqtune ${_p})
    if(_v)
      set_property(TARGET eqtune_internal PROPERTY ${_p} "${_v}")
    endif()
  endforeach()
  # a static library passes all its dependencies on to whatever links it
  get_target_property(_v eqtune LINK_LIBRARIES)
  set_property(TARGET eqtune_internal PROPERTY INTERFACE_LINK_LIBRARIES "${_v}")
  set(EQTUNE_TEST_LIBRARY eqtune_internal)
else()
  set(EQTUNE_TEST_LIBRARY eqtune)
endif()

# For add_subdirectory() users: the same name as after find_package(eqtune).
add_library(eqtune::eqtune ALIAS eqtune)

# ---- installation -----------------------------------------------------------------------------
install(TARGETS eqtune EXPORT eqtuneTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} NAMELINK_COMPONENT Development
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS eqtune_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${EQTUNE_PUBLIC_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/eqtune)
install(FILES ${PROJECT_SOURCE_DIR}/man/eqtune.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/eqtune)

install(EXPORT eqtuneTargets NAMESPACE eqtune::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/eqtune)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/eqtuneConfig.cmake.in
  ${PROJECT_BINARY_DIR}/eqtuneConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/eqtune)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/eqtuneConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/eqtuneConfig.cmake ${PROJECT_BINARY_DIR}/eqtuneConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/eqtune)

# pkg-config: relocatable (prefix relative to the .pc file, so --prefix at install time works);
# Requires.private/Libs.private are what `pkg-config --static --libs eqtune` needs.
file(RELATIVE_PATH EQTUNE_PC_PREFIX_REL
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
string(REGEX REPLACE "/$" "" EQTUNE_PC_PREFIX_REL "${EQTUNE_PC_PREFIX_REL}")
set(EQTUNE_PC_LIBS_PRIVATE "-lm")
if(OpenMP_C_FOUND)
  string(PREPEND EQTUNE_PC_LIBS_PRIVATE "${OpenMP_C_FLAGS} ")
endif()
configure_file(${PROJECT_SOURCE_DIR}/cmake/eqtune.pc.in ${PROJECT_BINARY_DIR}/eqtune.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/eqtune.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# ---- the man page: man/eqtune.1 is generated from the help texts and checked in ---------------
# (the ctest man_page fails when it no longer matches them); regenerate it with
#   cmake --build build --target eqtune-man      (needs help2man and python3)
find_program(EQTUNE_HELP2MAN help2man)
find_package(Python3 COMPONENTS Interpreter QUIET)
if(EQTUNE_HELP2MAN AND Python3_Interpreter_FOUND)
  add_custom_target(eqtune-man
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/man/mkman.py $<TARGET_FILE:eqtune_cli>
            ${PROJECT_SOURCE_DIR}/man/eqtune.1
    DEPENDS eqtune_cli
    COMMENT "Regenerating man/eqtune.1 from eqtune --help and eqtune COMMAND --help"
    VERBATIM)
endif()
