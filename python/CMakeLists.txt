# The Python package mdem: the _core extension module (src/bindings.cpp, Debian's pybind11)
# beside the pure-Python layer (mdem/__init__.py), both in the build's python/mdem/, so that
# PYTHONPATH=<build>/python imports it (`make python`); `pip install .` builds the same
# module through setup.py. On when pybind11 and Python's headers are found.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  # Debian's interpreter, whose numpy and pytest the tests use (a `python3` on PATH may be
  # another one).
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 QUIET COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
if(Python_FOUND)
  find_package(pybind11 2.10 CONFIG QUIET)
endif()
set(mdem_python_found OFF)
if(Python_FOUND AND pybind11_FOUND)
  set(mdem_python_found ON)
endif()
option(MDEM_BUILD_PYTHON "Build the Python module (python/, needs pybind11-dev)" ${mdem_python_found})
if(NOT MDEM_BUILD_PYTHON)
  return()
endif()
if(NOT mdem_python_found)
  message(FATAL_ERROR "MDEM_BUILD_PYTHON: pybind11 (pybind11-dev) or Python's headers "
                      "(python3-dev) not found")
endif()

set(MDEM_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR} CACHE INTERNAL "where the package mdem is built")
# NO_EXTRAS: no link-time optimisation (the libraries it links are built without) and no
# stripping.
pybind11_add_module(mdem_python MODULE NO_EXTRAS src/bindings.cpp)
set_target_properties(mdem_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${MDEM_PYTHON_DIR}/mdem)
target_link_libraries(mdem_python PRIVATE mdem_run mdem_warnings)
target_include_directories(mdem_python PRIVATE ${CMAKE_BINARY_DIR}/generated)
configure_file(mdem/__init__.py ${MDEM_PYTHON_DIR}/mdem/__init__.py COPYONLY)

if(MDEM_BUILD_TESTS)
  add_test(NAME python.pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set(python_test_env "PYTHONPATH=${MDEM_PYTHON_DIR};MDEM_EXE=$<TARGET_FILE:mdem>")
  if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=address")
    # The sanitized suite (make test-sanitize): the interpreter is not built with the
    # sanitizers, so their runtimes are loaded first; its own allocations are not ours to
    # report, so leaks are not checked here (the C++ suites check them).
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE asan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so
                    OUTPUT_VARIABLE ubsan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND python_test_env "LD_PRELOAD=${asan_runtime} ${ubsan_runtime}"
         "ASAN_OPTIONS=detect_leaks=0")
  endif()
  set_tests_properties(python.pytest PROPERTIES ENVIRONMENT "${python_test_env}" TIMEOUT 300)
endif()
