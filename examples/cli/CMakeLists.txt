# The `tiltctl` command-line tool: subcommands in cmd_*.cpp, registered in main.cpp.
find_package(CLI11 CONFIG REQUIRED)

tiltctl_add_example(tiltctl_cli main.cpp cmd_qp.cpp LIBS CLI11::CLI11)
set_target_properties(tiltctl_cli PROPERTIES OUTPUT_NAME tiltctl)

if(TILTCTL_INSTALL)
  include(GNUInstallDirs)
  install(TARGETS tiltctl_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

if(TILTCTL_BUILD_TESTS)
  add_test(NAME cli:qp
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/../../tests/cli/test_cli_qp.sh $<TARGET_FILE:tiltctl_cli>
            ${CMAKE_CURRENT_SOURCE_DIR}/../../tests/cli/data)
endif()
