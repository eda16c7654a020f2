# The Python interpreter for the binding (-DEQTUNE_PYTHON=ON): one that imports cffi and numpy.
# Debian's /usr/bin/python3 with python3-cffi and python3-numpy (scripts/setup --with-python) is
# tried first, since another python3 earlier on PATH (pyenv, a virtualenv) may lack them; give
# -DPython3_EXECUTABLE=... to choose. Included before any find_package(Python3), so that the
# tests and the man-page target use the same interpreter.
if(NOT Python3_EXECUTABLE)
  find_program(_eqtune_path_python3 python3)
  foreach(_py /usr/bin/python3 ${_eqtune_path_python3})
    if(EXISTS "${_py}")
      execute_process(COMMAND "${_py}" -c "import cffi, numpy" RESULT_VARIABLE _rc
                      OUTPUT_QUIET ERROR_QUIET)
      if(_rc EQUAL 0)
        set(Python3_EXECUTABLE "${_py}" CACHE FILEPATH "Python interpreter (for the binding)")
        break()
      endif()
    endif()
  endforeach()
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(NOT Python3_Interpreter_FOUND OR NOT Python3_Development.Module_FOUND)
  message(FATAL_ERROR "EQTUNE_PYTHON=ON needs python3 with its headers: install them with "
                      "`apt-get install python3-dev python3-cffi python3-numpy` "
                      "(or scripts/setup --with-python)")
endif()
execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import cffi, numpy" RESULT_VARIABLE _rc
                OUTPUT_QUIET ERROR_QUIET)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "EQTUNE_PYTHON=ON: ${Python3_EXECUTABLE} cannot import cffi and numpy: "
                      "install them with `apt-get install python3-cffi python3-numpy` "
                      "(or scripts/setup --with-python), or give -DPython3_EXECUTABLE=...")
endif()
message(STATUS "eqtune: Python binding for ${Python3_EXECUTABLE} (${Python3_VERSION})")
