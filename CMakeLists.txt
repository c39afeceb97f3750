cmake_minimum_required(VERSION 3.20)
project(tubecert VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(TUBECERT_BUILD_TESTS "Build the unit tests" ON)
option(TUBECERT_BUILD_BENCHMARKS "Build the benchmarks under tests/bench" ON)

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

# ---- dependencies (Debian packages; scripts/setup.sh installs them) ----------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(Tubecert_GMP REQUIRED)      # cmake/FindTubecert_GMP.cmake: gmp + gmpxx
find_package(Tubecert_cddgmp REQUIRED)   # cmake/FindTubecert_cddgmp.cmake: libcddgmp only
pkg_check_modules(IPOPT IMPORTED_TARGET ipopt)
# SuiteSparse (Debian libsuitesparse-dev 5.12 ships no CMake config and no .pc): LDL and AMD
# factorise the KKT systems of the sparse MPC backend (mpc/sparse_qp.h). A hard requirement:
# the backend is always built, so every build runs the same tests.
find_package(Tubecert_SuiteSparse REQUIRED)  # cmake/FindTubecert_SuiteSparse.cmake
find_package(OpenMP COMPONENTS CXX)      # parallel sweeps (g++'s libgomp); optional
option(TUBECERT_WITH_MPI "Run sweeps under mpirun when MPI is found" ON)
if(TUBECERT_WITH_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)            # the C API only
  find_package(MPI COMPONENTS CXX)       # OpenMPI from Debian (libopenmpi-dev); optional
endif()

# ---- warnings: one set for every target of ours (the library, the program, tests, benchmarks,
# the Python module); CI builds with TUBECERT_WERROR=ON (.ci/run), so a warning fails it.
option(TUBECERT_WERROR "Treat compiler warnings as errors" OFF)
function(tubecert_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra $<$<BOOL:${TUBECERT_WERROR}>:-Werror>)
endfunction()

# ---- the library: every .cpp under src/ except the CLI and the certify and tune layers ------
file(GLOB_RECURSE TUBECERT_SOURCES CONFIGURE_DEPENDS
     "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
list(FILTER TUBECERT_SOURCES EXCLUDE REGEX "/src/(cli|certify|tune)/")

add_library(tubecert ${TUBECERT_SOURCES})
add_library(tubecert::tubecert ALIAS tubecert)
# The version in the envelope of every JSON result (src/io/json_envelope.h): on this one file
# only, so that a new version does not rebuild the library.
set_source_files_properties(src/io/json_envelope.cpp PROPERTIES
  COMPILE_DEFINITIONS "TUBECERT_VERSION=\"${PROJECT_VERSION}\"")
target_include_directories(tubecert PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
# Eigen and GMP appear in public headers (double and exact-rational matrices).
target_link_libraries(tubecert
  PUBLIC Eigen3::Eigen Tubecert::GMP
  PRIVATE Tubecert::cddgmp yaml-cpp nlohmann_json::nlohmann_json fmt::fmt)
# SuiteSparse through its imported target (found again by tubecertConfig.cmake): only
# src/mpc/sparse_qp.cpp includes its headers.
target_link_libraries(tubecert PRIVATE Tubecert::SuiteSparse)
if(IPOPT_FOUND)
  target_link_libraries(tubecert PRIVATE PkgConfig::IPOPT)
  target_compile_definitions(tubecert PRIVATE TUBECERT_HAVE_IPOPT=1)
endif()
if(OpenMP_CXX_FOUND)
  target_link_libraries(tubecert PRIVATE OpenMP::OpenMP_CXX)
  target_compile_definitions(tubecert PRIVATE TUBECERT_HAVE_OPENMP=1)
endif()
tubecert_warnings(tubecert)
# GCC 12 warns -Wrestrict inside std::string (a memcpy in char_traits.h reached from operator+
# and insert, "accessing 9223372036854775809 or more bytes ... may overlap") where the sizes
# cannot overlap: a false positive of that release's range analysis. Off for GCC 12 only, on the
# files where it appears.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
   AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  set_source_files_properties(src/eval/metrics.cpp src/geometry/polytope_text.cpp src/geometry/rational.cpp
                              src/io/evaluation_page.cpp src/io/output_files.cpp src/io/run_log_file.cpp
                              src/io/sets_report.cpp src/io/svg_plot.cpp src/io/problem_writer.cpp src/io/tune_section.cpp
                              PROPERTIES COMPILE_OPTIONS -Wno-restrict)
endif()
set_target_properties(tubecert PROPERTIES POSITION_INDEPENDENT_CODE ON)

# ---- proofs_check: the analysis checker, its own library (tubecert::proofs_check) ----------
# Its headers live in proofs_check/ and are used as <tubecert/proofs_check/...>: installed
# there, and in the build tree through a link from the build directory.
file(GLOB TUBECERT_PROOFS_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/proofs_check/*.cpp")
add_library(tubecert_proofs_check ${TUBECERT_PROOFS_SOURCES})
add_library(tubecert::proofs_check ALIAS tubecert_proofs_check)
set(TUBECERT_PROOFS_INCLUDE "${CMAKE_CURRENT_BINARY_DIR}/proofs_check_include")
file(MAKE_DIRECTORY "${TUBECERT_PROOFS_INCLUDE}/tubecert")
file(CREATE_LINK "${CMAKE_CURRENT_SOURCE_DIR}/proofs_check" "${TUBECERT_PROOFS_INCLUDE}/tubecert/proofs_check" SYMBOLIC)
target_include_directories(tubecert_proofs_check PUBLIC
  $<BUILD_INTERFACE:${TUBECERT_PROOFS_INCLUDE}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tubecert_proofs_check PUBLIC tubecert PRIVATE nlohmann_json::nlohmann_json fmt::fmt)
tubecert_warnings(tubecert_proofs_check)
set_target_properties(tubecert_proofs_check PROPERTIES EXPORT_NAME proofs_check POSITION_INDEPENDENT_CODE ON)

# ---- certify: the verdict of every stage, its own library (tubecert::certify) --------------
# Above proofs_check, whose verdict is one of its lines; certify, reproduce, tune and the Python
# module call it.
file(GLOB TUBECERT_CERTIFY_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/certify/*.cpp")
add_library(tubecert_certify ${TUBECERT_CERTIFY_SOURCES})
add_library(tubecert::certify ALIAS tubecert_certify)
target_include_directories(tubecert_certify PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tubecert_certify PUBLIC tubecert tubecert_proofs_check PRIVATE fmt::fmt)
tubecert_warnings(tubecert_certify)
set_target_properties(tubecert_certify PROPERTIES EXPORT_NAME certify POSITION_INDEPENDENT_CODE ON)

# ---- tune: the design search under certificates (tubecert::tune, docs/tune.md) -------------
file(GLOB TUBECERT_TUNE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/tune/*.cpp")
add_library(tubecert_tune ${TUBECERT_TUNE_SOURCES})
add_library(tubecert::tune ALIAS tubecert_tune)
target_include_directories(tubecert_tune PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tubecert_tune PUBLIC tubecert_certify PRIVATE fmt::fmt nlohmann_json::nlohmann_json)
tubecert_warnings(tubecert_tune)
set_target_properties(tubecert_tune PROPERTIES EXPORT_NAME tune POSITION_INDEPENDENT_CODE ON)

# ---- the command-line program ----------------------------------------------------------
file(GLOB TUBECERT_CLI_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.cpp")
add_executable(tubecert_cli ${TUBECERT_CLI_SOURCES})
set_target_properties(tubecert_cli PROPERTIES OUTPUT_NAME tubecert)
target_include_directories(tubecert_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
# MPI first: Ipopt's sequential MUMPS exports a stub MPI_Comm_rank (always 0) that must not
# shadow OpenMPI's, and the dynamic linker takes the first definition in link order.
if(MPI_CXX_FOUND)
  target_link_libraries(tubecert_cli PRIVATE MPI::MPI_CXX)
  target_compile_definitions(tubecert_cli PRIVATE TUBECERT_HAVE_MPI=1)
endif()
target_link_libraries(tubecert_cli PRIVATE tubecert tubecert_proofs_check tubecert_certify tubecert_tune CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
tubecert_warnings(tubecert_cli)
target_compile_definitions(tubecert_cli PRIVATE TUBECERT_VERSION="${PROJECT_VERSION}")

# ---- tests: one Boost.Test executable per tests/test_*.cpp ------------------------------
if(TUBECERT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(python)  # the Python module tubecert (pybind11; python/CMakeLists.txt, docs/python.md)

# ---- install + exported package config ---------------------------------------------------
include(CMakePackageConfigHelpers)
install(TARGETS tubecert tubecert_proofs_check tubecert_certify tubecert_tune EXPORT tubecertTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS tubecert_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/tubecert DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY proofs_check/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tubecert/proofs_check
        FILES_MATCHING PATTERN "*.h")
install(FILES cmake/FindTubecert_GMP.cmake cmake/FindTubecert_cddgmp.cmake cmake/FindTubecert_SuiteSparse.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tubecert)
install(EXPORT tubecertTargets NAMESPACE tubecert::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tubecert)
configure_package_config_file(cmake/tubecertConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/tubecertConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tubecert)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/tubecertConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/tubecertConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/tubecertConfigVersion.cmake"
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tubecert)
