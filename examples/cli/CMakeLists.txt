# The `tiltctl` command-line tool: subcommands in cmd_*.cpp, registered in main.cpp.
find_package(CLI11 CONFIG REQUIRED)
find_package(Threads REQUIRED)  # tiltctl sweep runs its cases in parallel
if(NOT TARGET tiltctl::vehicle_io)
  message(FATAL_ERROR "the tiltctl tool needs toml++ for vehicle and experiment files "
                      "(tiltctl::vehicle_io; "
                      "Debian: libtomlplusplus-dev)")
endif()

tiltctl_add_example(tiltctl_cli main.cpp cmd_qp.cpp cmd_vehicle.cpp cmd_allocate.cpp cmd_simulate.cpp
                    LIBS CLI11::CLI11 tiltctl::vehicle_io Threads::Threads)
set_target_properties(tiltctl_cli PROPERTIES OUTPUT_NAME tiltctl)
target_include_directories(tiltctl_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)  # common/

if(TILTCTL_INSTALL)
  include(GNUInstallDirs)
  install(TARGETS tiltctl_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

if(TILTCTL_BUILD_TESTS)
  add_test(NAME cli:qp
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/../../tests/cli/test_cli_qp.sh $<TARGET_FILE:tiltctl_cli>
            ${CMAKE_CURRENT_SOURCE_DIR}/../../tests/cli/data)
  add_test(NAME cli:vehicle
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/../../tests/cli/test_cli_vehicle.sh
            $<TARGET_FILE:tiltctl_cli> ${CMAKE_CURRENT_SOURCE_DIR}/../../tests/data/vehicles)
  add_test(NAME cli:allocate
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/../../tests/cli/test_cli_allocate.sh
            $<TARGET_FILE:tiltctl_cli> ${CMAKE_CURRENT_SOURCE_DIR}/../../tests/data/vehicles)
  add_test(NAME cli:simulate
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/../../tests/cli/test_cli_simulate.sh
            $<TARGET_FILE:tiltctl_cli> ${CMAKE_CURRENT_SOURCE_DIR}/../../tests/cli/data)
endif()
