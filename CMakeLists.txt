cmake_minimum_required(VERSION 3.21)  # PROJECT_IS_TOP_LEVEL

# The version lives in include/tiltctl/version.hpp; read it from there.
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/include/tiltctl/version.hpp" _tiltctl_version_lines
     REGEX "#define TILTCTL_VERSION_(MAJOR|MINOR|PATCH) ")
foreach(_line IN LISTS _tiltctl_version_lines)
  string(REGEX MATCH "TILTCTL_VERSION_(MAJOR|MINOR|PATCH) ([0-9]+)" _m "${_line}")
  set(_tiltctl_${CMAKE_MATCH_1} ${CMAKE_MATCH_2})
endforeach()

project(tiltctl
  VERSION ${_tiltctl_MAJOR}.${_tiltctl_MINOR}.${_tiltctl_PATCH}
  DESCRIPTION "Dynamics and control of tilt-rotor multicopters: LQR/LQT, observers, MPC, QP"
  LANGUAGES CXX)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")

option(TILTCTL_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(TILTCTL_BUILD_EXAMPLES "Build the examples and the tiltctl command-line tool"
       ${PROJECT_IS_TOP_LEVEL})
option(TILTCTL_BUILD_BENCHMARKS "Build the Google Benchmark suites" ${PROJECT_IS_TOP_LEVEL})
option(TILTCTL_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
option(TILTCTL_INSTALL "Generate the install rules" ${PROJECT_IS_TOP_LEVEL})
option(TILTCTL_UNITY_TESTS "Compile each test executable in batches (faster builds)" ON)
option(TILTCTL_WERROR "Treat warnings as errors on our own targets" OFF)
option(TILTCTL_COMPILE_CHECKS
       "With the tests: compile every public header alone, and the API without exceptions" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(tiltctl INTERFACE)
add_library(tiltctl::tiltctl ALIAS tiltctl)
target_compile_features(tiltctl INTERFACE cxx_std_17)
target_link_libraries(tiltctl INTERFACE Eigen3::Eigen)
target_include_directories(tiltctl INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

# Vehicle files (include/tiltctl/io/vehicle_file.hpp) need toml++; they get their own target so
# that tiltctl::tiltctl stays Eigen-only. Debian: libtomlplusplus-dev.
find_package(tomlplusplus 3 QUIET)
if(tomlplusplus_FOUND)
  set(TILTCTL_HAS_VEHICLE_IO ON)
  add_library(tiltctl_vehicle_io INTERFACE)
  add_library(tiltctl::vehicle_io ALIAS tiltctl_vehicle_io)
  set_target_properties(tiltctl_vehicle_io PROPERTIES EXPORT_NAME vehicle_io)
  target_link_libraries(tiltctl_vehicle_io INTERFACE tiltctl tomlplusplus::tomlplusplus)
else()
  set(TILTCTL_HAS_VEHICLE_IO OFF)
  message(STATUS "tiltctl: toml++ not found; no tiltctl::vehicle_io (vehicle files)")
endif()

if(TILTCTL_BUILD_TESTS OR TILTCTL_BUILD_EXAMPLES OR TILTCTL_BUILD_BENCHMARKS
   OR TILTCTL_BUILD_FUZZERS)
  include(tiltctlHelpers)
endif()

if(TILTCTL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TILTCTL_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(TILTCTL_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(TILTCTL_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

if(TILTCTL_INSTALL)
  set(TILTCTL_CONFIG_DIR ${CMAKE_INSTALL_DATADIR}/cmake/tiltctl)  # header-only: arch-independent
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS tiltctl EXPORT tiltctlTargets)
  if(TILTCTL_HAS_VEHICLE_IO)
    install(TARGETS tiltctl_vehicle_io EXPORT tiltctlTargets)
  endif()
  install(EXPORT tiltctlTargets NAMESPACE tiltctl:: DESTINATION ${TILTCTL_CONFIG_DIR})
  configure_package_config_file(cmake/tiltctlConfig.cmake.in
    ${PROJECT_BINARY_DIR}/tiltctlConfig.cmake INSTALL_DESTINATION ${TILTCTL_CONFIG_DIR})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/tiltctlConfigVersion.cmake
    COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
  install(FILES ${PROJECT_BINARY_DIR}/tiltctlConfig.cmake
                ${PROJECT_BINARY_DIR}/tiltctlConfigVersion.cmake
          DESTINATION ${TILTCTL_CONFIG_DIR})

  # pkg-config (`pkg-config --cflags tiltctl`): header-only, so arch-independent, in
  # <datadir>/pkgconfig; relocatable through ${pcfiledir}.
  set(TILTCTL_PC_DIR ${CMAKE_INSTALL_DATADIR}/pkgconfig)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_DATADIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
    set(TILTCTL_PC_PREFIX_FROM_PCDIR "")
    set(TILTCTL_PC_INCLUDEDIR "${CMAKE_INSTALL_FULL_INCLUDEDIR}")
  else()
    file(RELATIVE_PATH TILTCTL_PC_PREFIX_FROM_PCDIR "/prefix/${TILTCTL_PC_DIR}" "/prefix")
    string(REGEX REPLACE "/$" "" TILTCTL_PC_PREFIX_FROM_PCDIR "${TILTCTL_PC_PREFIX_FROM_PCDIR}")
    set(TILTCTL_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
  endif()
  configure_file(cmake/tiltctl.pc.in ${PROJECT_BINARY_DIR}/tiltctl.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/tiltctl.pc DESTINATION ${TILTCTL_PC_DIR})
  install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/tiltctl)
endif()
