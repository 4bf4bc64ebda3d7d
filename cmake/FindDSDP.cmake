# FindDSDP: locate the DSDP 5.8 semidefinite programming library (Debian: libdsdp-dev).
# DSDP ships neither a CMake config nor a pkg-config file. Defines the imported target DSDP::dsdp.
find_path(DSDP_INCLUDE_DIR dsdp5.h PATH_SUFFIXES dsdp)
find_library(DSDP_LIBRARY NAMES dsdp)
find_package(LAPACK QUIET)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(DSDP REQUIRED_VARS DSDP_LIBRARY DSDP_INCLUDE_DIR LAPACK_FOUND)
if(DSDP_FOUND AND NOT TARGET DSDP::dsdp)
  add_library(DSDP::dsdp UNKNOWN IMPORTED)
  set_target_properties(DSDP::dsdp PROPERTIES
    IMPORTED_LOCATION "${DSDP_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${DSDP_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "LAPACK::LAPACK;m")
endif()
mark_as_advanced(DSDP_INCLUDE_DIR DSDP_LIBRARY)
