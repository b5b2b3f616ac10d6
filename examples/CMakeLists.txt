# Small programs per module, the tiltctl command-line tool (cli/), and the main job.
# Also builds on its own against an installed tiltctl:  cmake -S examples -B build-examples
if(NOT TARGET tiltctl::tiltctl)
  cmake_minimum_required(VERSION 3.21)
  project(tiltctl_examples LANGUAGES CXX)
  find_package(tiltctl CONFIG REQUIRED)
  function(tiltctl_add_example name)
    cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
    add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
    target_link_libraries(${name} PRIVATE tiltctl::tiltctl ${ARG_LIBS})
  endfunction()
  function(tiltctl_set_warnings target)
  endfunction()
endif()

tiltctl_add_example(thesis_controllers design/thesis_controllers.cpp)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt)
  add_subdirectory(cli)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_firmware/CMakeLists.txt)
  add_subdirectory(bench_firmware)
endif()

# Every reader of the tools refuses FIFOs, devices and over-cap files within a second
# (tests/cli/test_cli_untrusted_files.sh; it needs both programs).
if(TILTCTL_BUILD_TESTS AND TARGET tiltctl_cli AND TARGET trbc_bench)
  add_test(NAME cli:untrusted_files
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/../tests/cli/test_cli_untrusted_files.sh
            $<TARGET_FILE:tiltctl_cli> $<TARGET_FILE:trbc_bench>
            ${CMAKE_CURRENT_SOURCE_DIR}/bench_firmware/config)
endif()
