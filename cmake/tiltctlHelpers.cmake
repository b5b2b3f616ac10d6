# Helpers for tiltctl's own targets: warnings, tests, examples, benchmarks.
# Warnings are set here, on our targets only, never on the INTERFACE target users link to.

function(tiltctl_set_warnings target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wnon-virtual-dtor
    -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wdouble-promotion)
  if(TILTCTL_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# tiltctl_add_test(NAME src... [LIBS lib...]) — a Catch2 executable, each case registered in CTest.
function(tiltctl_add_test name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE tiltctl::tiltctl tiltctl_test_support
                        Catch2::Catch2WithMain ${ARG_LIBS})
  tiltctl_set_warnings(${name})
  # TILTCTL_TEST_OPTIMIZATION (e.g. -O1) overrides the build type's level for the test
  # executables only: scripts/test.sh's Release build compiles them at -O1, a third less
  # compile time than -O2, while the benchmarks and the tool keep -O2.
  if(TILTCTL_TEST_OPTIMIZATION)
    target_compile_options(${name} PRIVATE ${TILTCTL_TEST_OPTIMIZATION})
  endif()
  # Test files share heavy Eigen instantiations (eigensolvers, SVD, matrix exponential):
  # compiling them in batches instead of one by one cuts the build time several-fold.
  # File-local helpers therefore need names unique within their module.
  if(TILTCTL_UNITY_TESTS)
    set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 4)
  endif()
  catch_discover_tests(${name} TEST_PREFIX "${name}:")
endfunction()

# tiltctl_add_example(NAME src... [LIBS lib...])
function(tiltctl_add_example name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE tiltctl::tiltctl ${ARG_LIBS})
  tiltctl_set_warnings(${name})
endfunction()
