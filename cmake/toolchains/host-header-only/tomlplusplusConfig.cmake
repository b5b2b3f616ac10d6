# toml++ for a cross build (cmake/toolchains/beaglebone-armhf.cmake): the host's headers,
# compiled header-only (TOML_HEADER_ONLY=1) instead of linking the host's shared library.
include(${CMAKE_CURRENT_LIST_DIR}/host_headers.cmake)
if(NOT TARGET tomlplusplus::tomlplusplus)
  tiltctl_host_headers(_tiltctl_toml_dir toml++)
  add_library(tomlplusplus::tomlplusplus INTERFACE IMPORTED)
  set_target_properties(tomlplusplus::tomlplusplus PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES ${_tiltctl_toml_dir}
    INTERFACE_COMPILE_DEFINITIONS TOML_HEADER_ONLY=1
    INTERFACE_COMPILE_FEATURES cxx_std_17)
endif()
