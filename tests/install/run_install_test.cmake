# Stages `cmake --install`, then
#  1. configures, builds and runs a consumer that only knows find_package(tiltctl CONFIG REQUIRED);
#  2. asks pkg-config for tiltctl's flags with only the staged <datadir>/pkgconfig added to its
#     path, checks they name the staged headers and Eigen's, and compiles and runs the same
#     consumer with nothing but those flags;
#  3. checks the license is installed.
file(REMOVE_RECURSE ${STAGE_DIR} ${CONSUMER_BUILD})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${STAGE_DIR}
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "cmake --install failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${CONSUMER_SRC} -B ${CONSUMER_BUILD}
                        -DCMAKE_PREFIX_PATH=${STAGE_DIR} -DCMAKE_CXX_COMPILER=${CXX}
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configuring the consumer failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${CONSUMER_BUILD} RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "building the consumer failed (${rc})")
endif()
execute_process(COMMAND ${CONSUMER_BUILD}/consumer RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "the consumer failed (${rc})")
endif()

# 2. pkg-config.
if(NOT PKG_CONFIG)
  message(FATAL_ERROR "pkg-config not found: the pkg-config half of the install test needs it "
                      "(Debian: apt-get install pkgconf; scripts/setup.sh installs it)")
endif()
set(_pc_dir ${STAGE_DIR}/${INSTALL_DATADIR}/pkgconfig)
if(NOT EXISTS ${_pc_dir}/tiltctl.pc)
  message(FATAL_ERROR "tiltctl.pc is not installed in ${_pc_dir}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E env PKG_CONFIG_PATH=${_pc_dir}
                        ${PKG_CONFIG} --cflags tiltctl
                OUTPUT_VARIABLE _cflags ERROR_VARIABLE _pc_err RESULT_VARIABLE rc
                OUTPUT_STRIP_TRAILING_WHITESPACE)
if(rc)
  message(FATAL_ERROR "pkg-config --cflags tiltctl failed (${rc}): ${_pc_err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E env PKG_CONFIG_PATH=${_pc_dir}
                        ${PKG_CONFIG} --modversion tiltctl
                OUTPUT_VARIABLE _version OUTPUT_STRIP_TRAILING_WHITESPACE)
message(STATUS "pkg-config: tiltctl ${_version}: ${_cflags}")
# The include directory must be the staged one (pkg-config may print it unnormalised, e.g.
# .../share/pkgconfig/../../include), and Eigen's must come through `Requires: eigen3`.
separate_arguments(_cflag_list UNIX_COMMAND "${_cflags}")
set(_found_stage OFF)
set(_found_eigen OFF)
file(REAL_PATH ${STAGE_DIR}/include _stage_include)
foreach(_flag IN LISTS _cflag_list)
  if(_flag MATCHES "^-I(.+)$")
    file(REAL_PATH "${CMAKE_MATCH_1}" _dir)
    if(_dir STREQUAL _stage_include)
      set(_found_stage ON)
    endif()
    if(EXISTS "${_dir}/Eigen/Core")
      set(_found_eigen ON)
    endif()
  endif()
endforeach()
if(NOT _found_stage)
  message(FATAL_ERROR "pkg-config --cflags tiltctl (${_cflags}) does not name ${_stage_include}")
endif()
if(NOT _found_eigen)
  message(FATAL_ERROR "pkg-config --cflags tiltctl (${_cflags}) does not name Eigen's headers")
endif()
execute_process(COMMAND ${CXX} -std=c++17 ${_cflag_list} ${CONSUMER_SRC}/consumer.cpp
                        -o ${CONSUMER_BUILD}/consumer_pkgconfig
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "compiling the consumer with the pkg-config flags failed (${rc})")
endif()
execute_process(COMMAND ${CONSUMER_BUILD}/consumer_pkgconfig RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "the consumer built with the pkg-config flags failed (${rc})")
endif()

# 3. The license travels with the package.
if(NOT EXISTS ${STAGE_DIR}/${INSTALL_DATADIR}/doc/tiltctl/LICENSE)
  message(FATAL_ERROR "LICENSE is not installed in ${STAGE_DIR}/${INSTALL_DATADIR}/doc/tiltctl")
endif()
