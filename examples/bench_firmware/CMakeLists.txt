# trbc-bench: the firmware of the TRBC test bench (docs/firmware.md). Header-only parts in trbc/,
# the program in main.cpp. Builds natively and with the armhf cross toolchain
# (cmake/toolchains/beaglebone-armhf.cmake): it needs toml++ and CLI11 headers only, no test or
# benchmark framework, and at run time nothing but its configuration file.
find_package(CLI11 CONFIG REQUIRED)
if(NOT TARGET tiltctl::vehicle_io)
  message(FATAL_ERROR "trbc-bench reads its configuration with toml++ (tiltctl::vehicle_io; "
                      "Debian: libtomlplusplus-dev)")
endif()

tiltctl_add_example(trbc_bench main.cpp LIBS tiltctl::vehicle_io CLI11::CLI11)
set_target_properties(trbc_bench PROPERTIES OUTPUT_NAME trbc-bench)
target_include_directories(trbc_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/..)

if(TILTCTL_INSTALL)
  include(GNUInstallDirs)
  install(TARGETS trbc_bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

if(TILTCTL_BUILD_TESTS)
  add_test(NAME cli:trbc_bench
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/../../tests/cli/test_trbc_bench.sh
            $<TARGET_FILE:trbc_bench> ${CMAKE_CURRENT_SOURCE_DIR}/config)
endif()
