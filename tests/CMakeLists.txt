find_package(Boost 1.74 REQUIRED COMPONENTS unit_test_framework)

# Shared main for all test executables (Boost.Test, dynamic library).
add_library(tubecert_test_main STATIC test_main.cc)
target_link_libraries(tubecert_test_main PUBLIC Boost::unit_test_framework)
target_compile_definitions(tubecert_test_main PUBLIC BOOST_TEST_DYN_LINK)

# CGAL is an independent oracle in one test only (header-heavy: keep it out of the library).
find_package(CGAL QUIET)

file(GLOB TUBECERT_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp")
foreach(src ${TUBECERT_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  if(name STREQUAL "test_cgal_oracle" AND NOT CGAL_FOUND)
    message(STATUS "CGAL not found: test_cgal_oracle is not built")
    continue()
  endif()
  add_executable(${name} ${src})
  if(name STREQUAL "test_cgal_oracle")
    target_link_libraries(${name} PRIVATE CGAL::CGAL)
    # Under UBSan (the sanitize preset), CGAL's own Arrangement_2 iterators (reached from
    # minkowski_sum_2) static_cast an Arr_face* to the arrangement's derived Face type,
    # which UBSan's vptr check reports (/usr/include/CGAL/Arrangement_2/Arrangement_2_iterators.h:293;
    # CGAL issues #5241 and #9140). That is CGAL's header code, not tubecert's, so this test's
    # translation unit alone is compiled without the vptr check; every other UBSan check
    # stays on, and tubecert's library keeps all of them.
    if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=[^ ]*(undefined|vptr)")
      target_compile_options(${name} PRIVATE -fno-sanitize=vptr)
    endif()
  endif()
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE tubecert tubecert_proofs_check tubecert_certify tubecert_test_main fmt::fmt
                        nlohmann_json::nlohmann_json yaml-cpp)
  tubecert_warnings(${name})
  # The GCC 12 false positive of -Wrestrict inside std::string (CMakeLists.txt) also appears in
  # tests that build strings with operator+.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
     AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${name} PRIVATE -Wno-restrict)
  endif()
  if(name MATCHES "^test_tune")
    target_link_libraries(${name} PRIVATE tubecert_tune)  # the design search (docs/tune.md)
  endif()
  target_compile_definitions(${name} PRIVATE
    TUBECERT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TUBECERT_CLI="$<TARGET_FILE:tubecert_cli>")
  if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
    target_compile_definitions(${name} PRIVATE TUBECERT_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
  add_test(NAME ${name} COMMAND ${name})
endforeach()

if(TUBECERT_BUILD_BENCHMARKS)
  file(GLOB TUBECERT_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_*.cpp")
  foreach(src ${TUBECERT_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(${name} PRIVATE tubecert fmt::fmt)
    tubecert_warnings(${name})
    target_compile_definitions(${name} PRIVATE TUBECERT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
  # Exact hull engines compared (lrslib, Normaliz, PPL, CGAL); skipped unless all are installed.
  add_subdirectory(bench/engines)
endif()

# A consumer project built against the installed package (find_package(tubecert)), with this
# build's compiler and linker flags: a static library built with -fsanitize=... (the sanitize
# preset) links only into a program built with the same sanitizers.
add_test(NAME package_consumer
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/run_consumer.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 "${CMAKE_CXX_FLAGS}" "${CMAKE_EXE_LINKER_FLAGS}")

# docs/tutorial.md: every command it shows, with its exit status and key output.
add_test(NAME tutorial
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tutorial/run_tutorial.sh $<TARGET_FILE:tubecert_cli> ${PROJECT_SOURCE_DIR})
# docs/check-run.md: examples/saturated_lqr.py (Python, NumPy) writes a run log; check-run certifies it.
add_test(NAME check_run_python_example
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_run/run_python_example.sh $<TARGET_FILE:tubecert_cli> ${PROJECT_SOURCE_DIR})
# The report page: its HTML and, with Chromium, the rendered page (tests/report/).
add_subdirectory(report)
add_subdirectory(fuzz)
# The layer order of docs/architecture.md ("Modules, in dependency order") on every #include of
# src/, include/ and proofs_check/; the second test plants an upward include and passes only if
# the check reports it.
# The JSON outputs of tests/golden/cases.txt are those kept in tests/golden/outputs (a refactoring
# leaves them as they were; tests/golden/compare_json.py says what is compared and how).
add_test(NAME golden_json
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/golden/compare_json.py $<TARGET_FILE:tubecert_cli> ${PROJECT_SOURCE_DIR})
add_test(NAME layering COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME layering_catches_a_planted_include
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layers.py ${PROJECT_SOURCE_DIR} --plant)
