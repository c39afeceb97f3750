# A consumer of the installed tubecert package (run by tests/package/run_consumer.sh).
cmake_minimum_required(VERSION 3.20)
project(tubecert_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(tubecert 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE tubecert::tubecert tubecert::proofs_check)
# The library's worked example (examples/cpp/pipeline.cpp): design, sets, runs, the certify verdict.
add_executable(pipeline ${TUBECERT_SOURCE_DIR}/examples/cpp/pipeline.cpp)
target_link_libraries(pipeline PRIVATE tubecert::certify)
