# Finds GMP and its C++ interface gmpxx (exact rationals, mpq_class). Defines Tubecert::GMP.
find_path(TUBECERT_GMPXX_INCLUDE_DIR gmpxx.h)
find_library(TUBECERT_GMP_LIBRARY gmp)
find_library(TUBECERT_GMPXX_LIBRARY gmpxx)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Tubecert_GMP DEFAULT_MSG
  TUBECERT_GMPXX_INCLUDE_DIR TUBECERT_GMP_LIBRARY TUBECERT_GMPXX_LIBRARY)
if(Tubecert_GMP_FOUND AND NOT TARGET Tubecert::GMP)
  add_library(Tubecert::GMP INTERFACE IMPORTED)
  set_target_properties(Tubecert::GMP PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${TUBECERT_GMPXX_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${TUBECERT_GMPXX_LIBRARY};${TUBECERT_GMP_LIBRARY}")
endif()
