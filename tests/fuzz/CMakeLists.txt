# libFuzzer targets: one executable per tests/fuzz/fuzz_<name>.cpp, each with its seed corpus in
# tests/fuzz/corpus/<name>/ (read-only: scripts/fuzz.sh fuzzes a copy). Enabled by
# -DTILTCTL_BUILD_FUZZERS=ON; scripts/fuzz.sh configures, builds and runs them all.

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR
    "TILTCTL_BUILD_FUZZERS=ON needs clang (libFuzzer), but the C++ compiler is "
    "${CMAKE_CXX_COMPILER_ID} (${CMAKE_CXX_COMPILER}). Configure a separate build directory "
    "with -DCMAKE_CXX_COMPILER=clang++ (or CXX=clang++), as scripts/fuzz.sh does.")
endif()

set(TILTCTL_FUZZ_SANITIZERS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)

# Fail here, clearly, rather than at the first link: clang without its runtimes (Debian:
# libclang-rt-<version>-dev) compiles but cannot link -fsanitize=fuzzer.
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS "-fsanitize=fuzzer,address,undefined")
set(CMAKE_REQUIRED_LINK_OPTIONS "-fsanitize=fuzzer,address,undefined")
check_cxx_source_compiles([[
  #include <cstddef>
  #include <cstdint>
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }
]] TILTCTL_HAVE_LIBFUZZER)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LINK_OPTIONS)
if(NOT TILTCTL_HAVE_LIBFUZZER)
  message(FATAL_ERROR
    "clang ${CMAKE_CXX_COMPILER_VERSION} cannot link -fsanitize=fuzzer,address,undefined: the "
    "sanitizer runtimes are missing (Debian: apt-get install libclang-rt-"
    "${CMAKE_CXX_COMPILER_VERSION_MAJOR}-dev, or the clang package of your version).")
endif()

file(GLOB _fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
set(_fuzz_targets)
foreach(_src IN LISTS _fuzz_sources)
  get_filename_component(_name ${_src} NAME_WE)  # fuzz_<name>
  if(_name MATCHES "^fuzz_(vehicle|experiment)_file$" AND NOT TARGET tiltctl::vehicle_io)
    message(STATUS "tiltctl: skipping ${_name} (needs toml++)")
    continue()
  endif()
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE tiltctl::tiltctl)
  if(_name MATCHES "^fuzz_(vehicle|experiment)_file$")
    target_link_libraries(${_name} PRIVATE tiltctl::vehicle_io)
  endif()
  # -O1 -g after any CMAKE_BUILD_TYPE flags, so it wins; asserts stay on unless NDEBUG is set.
  target_compile_options(${_name} PRIVATE ${TILTCTL_FUZZ_SANITIZERS} -g -O1
                         -fno-omit-frame-pointer)
  target_link_options(${_name} PRIVATE ${TILTCTL_FUZZ_SANITIZERS})
  tiltctl_set_warnings(${_name})
  list(APPEND _fuzz_targets ${_name})
endforeach()

# `cmake --build <dir> --target tiltctl_fuzzers` builds every fuzz target.
add_custom_target(tiltctl_fuzzers)
if(_fuzz_targets)
  add_dependencies(tiltctl_fuzzers ${_fuzz_targets})
endif()
