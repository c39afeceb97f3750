# The Python module `tubecert` (pybind11 over the static library; docs/python.md).
#
# Built when TUBECERT_BUILD_PYTHON is ON (the default when pybind11 and the Python 3
# interpreter with its headers are found). The interpreter is Debian's /usr/bin/python3 when it
# exists (its packages python3-numpy, python3-pytest, python3-matplotlib are the ones
# scripts/setup.sh installs; a python3 earlier on PATH, e.g. a pyenv one, may not have them);
# pass -DPython3_EXECUTABLE=... to choose another.
#
# Layout in the build tree: <build>/python/tubecert/ holds _tubecert.<abi>.so and copies of
# python/tubecert/*.py, so <build>/python is an importable directory. TUBECERT_PYTHON_PTH
# writes a path file tubecert.pth into the interpreter's site directory pointing at it (see
# below); `cmake --install` installs the package under <prefix>/lib/python3/dist-packages.

if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG QUIET)
endif()

set(_tubecert_python_default OFF)
if(Python3_FOUND AND pybind11_FOUND)
  set(_tubecert_python_default ON)
endif()
# A sanitizer build's module would need the sanitizer runtime preloaded into Python.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=")
  set(_tubecert_python_default OFF)
endif()
option(TUBECERT_BUILD_PYTHON "Build the Python module tubecert (pybind11)" ${_tubecert_python_default})
if(NOT TUBECERT_BUILD_PYTHON)
  message(STATUS "tubecert: the Python module is not built (TUBECERT_BUILD_PYTHON=OFF; "
                 "pybind11 found: ${pybind11_FOUND}, Python3 found: ${Python3_FOUND})")
  return()
endif()
if(NOT (Python3_FOUND AND pybind11_FOUND))
  message(FATAL_ERROR "TUBECERT_BUILD_PYTHON needs pybind11-dev and python3-dev (scripts/setup.sh installs them)")
endif()

set(TUBECERT_PYTHON_DIR "${PROJECT_BINARY_DIR}/python")
set(TUBECERT_PYTHON_PKG "${TUBECERT_PYTHON_DIR}/tubecert")

file(GLOB TUBECERT_PY_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
pybind11_add_module(tubecert_python MODULE ${TUBECERT_PY_SOURCES})
# The static libraries are compiled with -fPIC (POSITION_INDEPENDENT_CODE ON in the top
# CMakeLists.txt), so they link into this shared module. tubecert::certify (certify.cpp) brings
# tubecert::proofs_check and tubecert with it.
target_link_libraries(tubecert_python PRIVATE tubecert::certify tubecert)
target_include_directories(tubecert_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(tubecert_python PRIVATE TUBECERT_VERSION="${PROJECT_VERSION}")
tubecert_warnings(tubecert_python)
set_target_properties(tubecert_python PROPERTIES
  OUTPUT_NAME _tubecert
  LIBRARY_OUTPUT_DIRECTORY "${TUBECERT_PYTHON_PKG}")

# The pure-Python part, copied beside the module at build time (edits propagate on rebuild).
file(GLOB TUBECERT_PY_FILES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tubecert/*.py")
set(_copied "")
foreach(f ${TUBECERT_PY_FILES})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT "${TUBECERT_PYTHON_PKG}/${name}"
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different "${f}" "${TUBECERT_PYTHON_PKG}/${name}"
                     DEPENDS "${f}" COMMENT "python/tubecert/${name}")
  list(APPEND _copied "${TUBECERT_PYTHON_PKG}/${name}")
endforeach()
add_custom_target(tubecert_python_files ALL DEPENDS ${_copied})
add_dependencies(tubecert_python tubecert_python_files)

# `import tubecert` without PYTHONPATH: a path file in the interpreter's site directory
# (Debian: /usr/lib/python3/dist-packages) whose one line is <build>/python. Written at
# configure time, by default only for the README's build directory (<source>/build) and only
# when that directory is writable (scripts/setup.sh runs as root), so that other build trees
# (the package test's, a sanitizer build) never re-point it.
set(_site "")
if(EXISTS /usr/lib/python3/dist-packages)
  set(_site /usr/lib/python3/dist-packages)
else()
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import site; print(site.getsitepackages()[0])"
                  OUTPUT_VARIABLE _site OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
set(_pth_default OFF)
if(PROJECT_BINARY_DIR STREQUAL "${PROJECT_SOURCE_DIR}/build" AND _site AND IS_DIRECTORY "${_site}")
  execute_process(COMMAND test -w "${_site}" RESULT_VARIABLE _not_writable)
  if(_not_writable EQUAL 0)
    set(_pth_default ON)
  endif()
endif()
option(TUBECERT_PYTHON_PTH "Write ${_site}/tubecert.pth pointing at ${TUBECERT_PYTHON_DIR}" ${_pth_default})
set(TUBECERT_PYTHON_SITE "${_site}" CACHE PATH "Where TUBECERT_PYTHON_PTH writes tubecert.pth")
if(TUBECERT_PYTHON_PTH)
  file(WRITE "${TUBECERT_PYTHON_SITE}/tubecert.pth" "${TUBECERT_PYTHON_DIR}\n")
  message(STATUS "tubecert: wrote ${TUBECERT_PYTHON_SITE}/tubecert.pth -> ${TUBECERT_PYTHON_DIR}")
endif()

install(TARGETS tubecert_python LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages/tubecert)
install(FILES ${TUBECERT_PY_FILES} DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages/tubecert)

# ---- tests (pytest, run by CTest) --------------------------------------------------------
if(TUBECERT_BUILD_TESTS)
  set(_env "PYTHONPATH=${TUBECERT_PYTHON_DIR}"
           "TUBECERT_CLI=$<TARGET_FILE:tubecert_cli>"
           "TUBECERT_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
           "MPLBACKEND=Agg")
  add_test(NAME python_pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_pytest PROPERTIES ENVIRONMENT "${_env}" TIMEOUT 900)
  add_test(NAME python_reference_figures
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/reference_figures.py
                   --out ${PROJECT_BINARY_DIR}/python_figures
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_reference_figures PROPERTIES ENVIRONMENT "${_env}" TIMEOUT 600)
  # The path file: a fresh interpreter without PYTHONPATH imports this build's module (skipped,
  # exit 77, when TUBECERT_PYTHON_PTH is off for this build tree).
  add_test(NAME python_import_without_pythonpath
           COMMAND ${CMAKE_COMMAND} -E env --unset=PYTHONPATH ${Python3_EXECUTABLE}
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_import.py ${TUBECERT_PYTHON_DIR}
                   $<IF:$<BOOL:${TUBECERT_PYTHON_PTH}>,pth,nopth>)
  set_tests_properties(python_import_without_pythonpath PROPERTIES SKIP_RETURN_CODE 77)
endif()
