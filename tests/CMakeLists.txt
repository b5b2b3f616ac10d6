find_package(Catch2 2.13 REQUIRED)
include(Catch)

# Shared test helpers (tests/support) and where the test vectors live.
add_library(tiltctl_test_support INTERFACE)
target_include_directories(tiltctl_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(tiltctl_test_support INTERFACE
  TILTCTL_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

set(TILTCTL_TEST_OPTIMIZATION "" CACHE STRING
    "Optimisation flag for the test executables only (e.g. -O1; empty: the build type's)")

# Which test executables to build: every module, plus "runtime" (the no-allocation tests).
# scripts/test.sh's sanitizer build narrows the list to keep CI within its time budget.
set(TILTCTL_TEST_MODULES "runtime;core;dynamics;allocation;control;mpc;io;qp;bench;sim;firmware" CACHE STRING
    "Test executables to build (modules of include/tiltctl, runtime, and firmware: the bench
    firmware of examples/bench_firmware)")

# Run-time steps may not allocate: Eigen's malloc check plus a global operator-new counter.
# Built without NDEBUG so that EIGEN_RUNTIME_NO_MALLOC's assertion is live. (Defined first,
# like the other large executables, so that parallel builds do not end on one long compile.)
if("runtime" IN_LIST TILTCTL_TEST_MODULES)
  file(GLOB _runtime_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/runtime/*.cpp)
  tiltctl_add_test(tiltctl_runtime_tests ${_runtime_srcs})
  target_compile_definitions(tiltctl_runtime_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  target_compile_options(tiltctl_runtime_tests PRIVATE -UNDEBUG)
endif()

# One executable per module; tests/<module>/test_<header>.cpp mirrors include/tiltctl/<module>/.
foreach(module IN LISTS TILTCTL_TEST_MODULES)
  if(module STREQUAL "runtime" OR (module STREQUAL "firmware" AND NOT TARGET tiltctl::vehicle_io))
    continue()  # runtime: above; the firmware reads its configuration with toml++
  endif()
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/test_*.cpp)
  if(NOT TARGET tiltctl::vehicle_io)  # vehicle and experiment files need toml++
    list(FILTER _srcs EXCLUDE REGEX "/test_(vehicle|experiment)_file\\.cpp$")
  endif()
  if(_srcs)
    tiltctl_add_test(tiltctl_${module}_tests ${_srcs})
  endif()
endforeach()
if(TARGET tiltctl_io_tests AND TARGET tiltctl::vehicle_io)
  target_link_libraries(tiltctl_io_tests PRIVATE tiltctl::vehicle_io)
endif()
# The bench firmware's tests (tests/firmware mirrors examples/bench_firmware/trbc/): its
# headers, and its configuration reader's toml++.
if(TARGET tiltctl_firmware_tests)
  target_include_directories(tiltctl_firmware_tests PRIVATE
                             ${PROJECT_SOURCE_DIR}/examples/bench_firmware)
  # One RUN iteration allocates nothing (test_bench_app.cpp): the runtime tests' counter.
  target_sources(tiltctl_firmware_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/runtime/alloc_counter.cpp)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/runtime/alloc_counter.cpp
                              TARGET_DIRECTORY tiltctl_firmware_tests
                              PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  target_link_libraries(tiltctl_firmware_tests PRIVATE tiltctl::vehicle_io)
endif()

# Compile checks (TILTCTL_COMPILE_CHECKS; the sanitizer build of scripts/test.sh turns them off,
# as they test the compiler's view of the API, not run-time behaviour): every public header
# compiles on its own, and the whole API builds and runs without exceptions and RTTI.
function(tiltctl_add_header_check target link_target)
  set(_tus)
  foreach(h IN LISTS ARGN)
    string(MAKE_C_IDENTIFIER "${h}" _id)
    set(_tu ${CMAKE_CURRENT_BINARY_DIR}/header_check/${_id}.cpp)
    file(CONFIGURE OUTPUT ${_tu} CONTENT "#include <${h}>\n#include <${h}>  // include guard\n")
    list(APPEND _tus ${_tu})
  endforeach()
  add_library(${target} OBJECT ${_tus})
  target_link_libraries(${target} PRIVATE ${link_target})
  tiltctl_set_warnings(${target})
  # Self-containment is a property of the text, not of optimised code: -O0 keeps the dozens of
  # single-header translation units cheap (the inline design-time functions are not optimised).
  target_compile_options(${target} PRIVATE -O0)
endfunction()

if(TILTCTL_COMPILE_CHECKS)
  file(GLOB_RECURSE _public_headers CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/include
       ${PROJECT_SOURCE_DIR}/include/tiltctl/*.hpp)
  # The toml++ headers of tiltctl::vehicle_io are checked on their own, against that target.
  set(_toml_regex "^tiltctl/io/(vehicle_file|experiment_file|detail/toml_reader)\\.hpp$")
  set(_toml_headers ${_public_headers})
  list(FILTER _toml_headers INCLUDE REGEX "${_toml_regex}")
  list(FILTER _public_headers EXCLUDE REGEX "${_toml_regex}")
  tiltctl_add_header_check(tiltctl_header_check tiltctl::tiltctl ${_public_headers})
  if(TARGET tiltctl::vehicle_io)
    tiltctl_add_header_check(tiltctl_header_check_vehicle_io tiltctl::vehicle_io ${_toml_headers})
  endif()

  # A program using the whole API, built with -fno-exceptions -fno-rtti, and run.
  add_executable(tiltctl_no_exceptions compile/no_exceptions.cpp)
  target_link_libraries(tiltctl_no_exceptions PRIVATE tiltctl::tiltctl)
  target_compile_options(tiltctl_no_exceptions PRIVATE -fno-exceptions -fno-rtti
                         ${TILTCTL_TEST_OPTIMIZATION})
  tiltctl_set_warnings(tiltctl_no_exceptions)
  add_test(NAME compile:no_exceptions COMMAND tiltctl_no_exceptions)
endif()

# find_package(tiltctl CONFIG REQUIRED) and `pkg-config --cflags tiltctl` from a staged install.
if(TILTCTL_INSTALL)
  find_program(TILTCTL_PKG_CONFIG NAMES pkg-config pkgconf)
  add_test(NAME install:find_package
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${PROJECT_BINARY_DIR}
      -DSTAGE_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_stage
      -DCONSUMER_SRC=${CMAKE_CURRENT_SOURCE_DIR}/install
      -DCONSUMER_BUILD=${CMAKE_CURRENT_BINARY_DIR}/install_consumer
      -DCXX=${CMAKE_CXX_COMPILER}
      -DPKG_CONFIG=${TILTCTL_PKG_CONFIG}
      -DINSTALL_DATADIR=${CMAKE_INSTALL_DATADIR}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run_install_test.cmake)
endif()
