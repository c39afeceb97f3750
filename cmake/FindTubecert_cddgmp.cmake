# Finds cddlib's GMP-rational build. Links libcddgmp ONLY: its pkg-config file also links
# libcdd, which defines the same dd_* symbols in double and crashes the GMP build
# (docs/geometry.md). GMPRATIONAL selects the rational dd_* API. Defines Tubecert::cddgmp.
find_path(TUBECERT_CDD_INCLUDE_DIR cdd.h PATH_SUFFIXES cddlib cdd)
find_library(TUBECERT_CDDGMP_LIBRARY cddgmp)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Tubecert_cddgmp DEFAULT_MSG
  TUBECERT_CDD_INCLUDE_DIR TUBECERT_CDDGMP_LIBRARY)
if(Tubecert_cddgmp_FOUND AND NOT TARGET Tubecert::cddgmp)
  add_library(Tubecert::cddgmp INTERFACE IMPORTED)
  set_target_properties(Tubecert::cddgmp PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${TUBECERT_CDD_INCLUDE_DIR}"
    INTERFACE_COMPILE_DEFINITIONS "GMPRATIONAL"
    INTERFACE_LINK_LIBRARIES "${TUBECERT_CDDGMP_LIBRARY}")
endif()
