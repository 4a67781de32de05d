# Finds Steven G. Johnson's cubature library (Debian: libcubature-dev), which ships no CMake package.
# Defines Cubature::Cubature.
find_path(CUBATURE_INCLUDE_DIR cubature.h)
find_library(CUBATURE_LIBRARY NAMES cubature)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Cubature REQUIRED_VARS CUBATURE_LIBRARY CUBATURE_INCLUDE_DIR)
if(Cubature_FOUND AND NOT TARGET Cubature::Cubature)
  add_library(Cubature::Cubature UNKNOWN IMPORTED)
  set_target_properties(Cubature::Cubature PROPERTIES IMPORTED_LOCATION "${CUBATURE_LIBRARY}"
                                                      INTERFACE_INCLUDE_DIRECTORIES "${CUBATURE_INCLUDE_DIR}")
endif()
mark_as_advanced(CUBATURE_INCLUDE_DIR CUBATURE_LIBRARY)
