# Google Benchmark suites: each benchmarks/bm_<module>.cpp is one executable. count_steps (no
# Google Benchmark) makes K calls of one run-time step, for instruction counts; it is the only
# target here when cross compiling, where Google Benchmark is not available
# (cmake/toolchains/beaglebone-armhf.cmake, scripts/cross-build.sh).
add_executable(count_steps count_steps.cpp)
target_link_libraries(count_steps PRIVATE tiltctl::tiltctl)
tiltctl_set_warnings(count_steps)

if(CMAKE_CROSSCOMPILING)
  find_package(benchmark QUIET)
  if(NOT benchmark_FOUND)
    message(STATUS "tiltctl: no Google Benchmark for the target; benchmarks: count_steps only")
    return()
  endif()
else()
  find_package(benchmark REQUIRED)
endif()

file(GLOB _bm_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bm_*.cpp)
foreach(src IN LISTS _bm_srcs)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE tiltctl::tiltctl benchmark::benchmark)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    TILTCTL_BENCHMARK_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  tiltctl_set_warnings(${name})
endforeach()

# Smoke runs in the test suite: every benchmark runs once, briefly (never a performance gate),
# and count_steps makes a few calls of every step.
if(TILTCTL_BUILD_TESTS)
  foreach(src IN LISTS _bm_srcs)
    get_filename_component(name ${src} NAME_WE)
    add_test(NAME benchmark_smoke:${name}
             COMMAND ${name} --benchmark_min_time=0.001 --benchmark_repetitions=1)
  endforeach()
  add_test(NAME benchmark_smoke:count_steps
           COMMAND sh -c "for s in $($<TARGET_FILE:count_steps> --list); do \
$<TARGET_FILE:count_steps> $s 3 || exit 1; done")
endif()
