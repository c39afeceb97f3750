# compare_hulls: tubecert's exact hull engine against lrslib, Normaliz, PPL, CGAL and cddlib
# (docs/geometry.md, "Exact hull engines compared"). A benchmark, not a test: built only when
# every library is installed (not in CI), never run by ctest. On Debian:
#   apt-get install -y liblrs-dev libnormaliz-dev libppl-dev libcgal-dev libcdd-dev
find_path(TUBECERT_LRS_INCLUDE_DIR lrslib/lrslib.h)
find_library(TUBECERT_LRS_LIBRARY lrs)
find_path(TUBECERT_NORMALIZ_INCLUDE_DIR libnormaliz/cone.h)
find_library(TUBECERT_NORMALIZ_LIBRARY normaliz)
# Debian builds Normaliz with e-antic (ENFNORMALIZ in nmz_config.h): its headers then need eanticxx.
find_library(TUBECERT_EANTICXX_LIBRARY eanticxx)
find_library(TUBECERT_EANTIC_LIBRARY eantic)
find_path(TUBECERT_PPL_INCLUDE_DIR ppl.hh PATH_SUFFIXES x86_64-linux-gnu)
find_library(TUBECERT_PPL_LIBRARY ppl)
find_library(TUBECERT_GMPXX_LIBRARY gmpxx)
find_library(TUBECERT_GMP_LIBRARY gmp)
find_package(CGAL QUIET)

set(_missing "")
foreach(v TUBECERT_LRS_INCLUDE_DIR TUBECERT_LRS_LIBRARY TUBECERT_NORMALIZ_INCLUDE_DIR TUBECERT_NORMALIZ_LIBRARY
          TUBECERT_PPL_INCLUDE_DIR TUBECERT_PPL_LIBRARY TUBECERT_GMPXX_LIBRARY TUBECERT_GMP_LIBRARY)
  if(NOT ${v})
    list(APPEND _missing ${v})
  endif()
endforeach()
if(NOT CGAL_FOUND)
  list(APPEND _missing CGAL)
endif()

if(_missing)
  message(STATUS "compare_hulls is not built (missing: ${_missing}); see tests/bench/engines/CMakeLists.txt")
  return()
endif()

add_executable(compare_hulls compare_hulls.cpp)
target_include_directories(compare_hulls PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_include_directories(compare_hulls SYSTEM PRIVATE ${TUBECERT_LRS_INCLUDE_DIR} ${TUBECERT_NORMALIZ_INCLUDE_DIR}
                           ${TUBECERT_PPL_INCLUDE_DIR})
target_link_libraries(compare_hulls PRIVATE tubecert fmt::fmt CGAL::CGAL ${TUBECERT_LRS_LIBRARY}
                      ${TUBECERT_NORMALIZ_LIBRARY} ${TUBECERT_PPL_LIBRARY} ${TUBECERT_GMPXX_LIBRARY}
                      ${TUBECERT_GMP_LIBRARY})
if(TUBECERT_EANTICXX_LIBRARY AND TUBECERT_EANTIC_LIBRARY)
  target_link_libraries(compare_hulls PRIVATE ${TUBECERT_EANTICXX_LIBRARY} ${TUBECERT_EANTIC_LIBRARY})
endif()
target_compile_definitions(compare_hulls PRIVATE TUBECERT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# CGAL's Convex_hull_d is deprecated in 5.5 (still shipped); it is one of the engines compared.
target_compile_definitions(compare_hulls PRIVATE CGAL_NO_DEPRECATION_WARNINGS)
