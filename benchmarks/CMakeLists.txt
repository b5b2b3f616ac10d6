# Google Benchmark suites: each benchmarks/bm_<module>.cpp is one executable.
find_package(benchmark REQUIRED)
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

# Smoke runs in the test suite: every benchmark runs once, briefly (never a performance gate).
if(TILTCTL_BUILD_TESTS)
  foreach(src IN LISTS _bm_srcs)
    get_filename_component(name ${src} NAME_WE)
    add_test(NAME benchmark_smoke:${name}
             COMMAND ${name} --benchmark_min_time=0.001 --benchmark_repetitions=1)
  endforeach()
endif()
