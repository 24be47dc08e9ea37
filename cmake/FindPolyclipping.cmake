# FindPolyclipping: the Clipper polygon library (Debian: libpolyclipping-dev), found without pkg-config.
#
# Defines the imported target Polyclipping::polyclipping (headers included as <polyclipping/clipper.hpp>)
# and Polyclipping_FOUND, Polyclipping_INCLUDE_DIR, Polyclipping_LIBRARY. Installed beside
# toothprepConfig.cmake so a consumer of toothprep::core needs neither pkg-config nor a find module of
# its own.
find_path(Polyclipping_INCLUDE_DIR NAMES polyclipping/clipper.hpp)
find_library(Polyclipping_LIBRARY NAMES polyclipping)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Polyclipping
  REQUIRED_VARS Polyclipping_LIBRARY Polyclipping_INCLUDE_DIR
  REASON_FAILURE_MESSAGE "install Debian's libpolyclipping-dev (the Clipper polygon library)")
mark_as_advanced(Polyclipping_INCLUDE_DIR Polyclipping_LIBRARY)
if(Polyclipping_FOUND AND NOT TARGET Polyclipping::polyclipping)
  add_library(Polyclipping::polyclipping UNKNOWN IMPORTED)
  set_target_properties(Polyclipping::polyclipping PROPERTIES
    IMPORTED_LOCATION "${Polyclipping_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${Polyclipping_INCLUDE_DIR}")
endif()
