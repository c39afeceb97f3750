# Finds SuiteSparse's LDL and AMD (Debian libsuitesparse-dev 5.12 ships no CMake config and no
# .pc file). Defines the imported target Tubecert::SuiteSparse (headers ldl.h, amd.h; libldl,
# libamd, libsuitesparseconfig), so that the exported tubecert targets name a target, not the
# absolute paths of this machine's libraries.
find_path(TUBECERT_SUITESPARSE_INCLUDE_DIR ldl.h PATH_SUFFIXES suitesparse)
find_library(TUBECERT_LDL_LIBRARY ldl)
find_library(TUBECERT_AMD_LIBRARY amd)
find_library(TUBECERT_SUITESPARSECONFIG_LIBRARY suitesparseconfig)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Tubecert_SuiteSparse
  REQUIRED_VARS TUBECERT_SUITESPARSE_INCLUDE_DIR TUBECERT_LDL_LIBRARY TUBECERT_AMD_LIBRARY
                TUBECERT_SUITESPARSECONFIG_LIBRARY
  REASON_FAILURE_MESSAGE "SuiteSparse LDL/AMD (ldl.h, amd.h, libldl, libamd, libsuitesparseconfig): install libsuitesparse-dev")
if(Tubecert_SuiteSparse_FOUND AND NOT TARGET Tubecert::SuiteSparse)
  add_library(Tubecert::SuiteSparse INTERFACE IMPORTED)
  set_target_properties(Tubecert::SuiteSparse PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${TUBECERT_SUITESPARSE_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${TUBECERT_LDL_LIBRARY};${TUBECERT_AMD_LIBRARY};${TUBECERT_SUITESPARSECONFIG_LIBRARY}")
endif()
