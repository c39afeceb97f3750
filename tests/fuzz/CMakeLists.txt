# libFuzzer harnesses (docs/reliability.md, "Fuzzing").
#
# Always built, with any compiler: replay_<harness>, the harness linked with replay_main.cpp,
# and one CTest test fuzz_replay_<harness> that runs it over corpus/<harness>/.
# With -DTUBECERT_FUZZ=ON and clang: also fuzz_<harness>, the libFuzzer executable
# (-fsanitize=fuzzer,address,undefined). For coverage inside the library, configure with
# CMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined (the docs give the command).
option(TUBECERT_FUZZ "Build the libFuzzer harnesses (clang only)" OFF)

set(TUBECERT_FUZZ_HARNESSES fuzz_problem_file fuzz_polytope fuzz_qp fuzz_zonotope fuzz_run_log)

if(TUBECERT_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "TUBECERT_FUZZ needs clang (libFuzzer); only the replay drivers are built")
endif()

foreach(harness ${TUBECERT_FUZZ_HARNESSES})

  add_executable(replay_${harness} replay_main.cpp ${harness}.cpp)
  target_link_libraries(replay_${harness} PRIVATE tubecert fmt::fmt yaml-cpp)
  add_test(NAME fuzz_replay_${harness}
           COMMAND replay_${harness} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${harness})

  if(TUBECERT_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_executable(${harness} ${harness}.cpp)
    target_compile_options(${harness} PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
    target_link_options(${harness} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${harness} PRIVATE tubecert fmt::fmt yaml-cpp)
  endif()
endforeach()
