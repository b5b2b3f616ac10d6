# CLI11 for a cross build (cmake/toolchains/beaglebone-armhf.cmake): the host's headers.
include(${CMAKE_CURRENT_LIST_DIR}/host_headers.cmake)
if(NOT TARGET CLI11::CLI11)
  tiltctl_host_headers(_tiltctl_cli11_dir CLI)
  add_library(CLI11::CLI11 INTERFACE IMPORTED)
  set_target_properties(CLI11::CLI11 PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES ${_tiltctl_cli11_dir}
    INTERFACE_COMPILE_FEATURES cxx_std_11)
endif()
