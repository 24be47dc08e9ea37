# Installs the toothprep build into WORK_DIR/prefix, then builds and runs tests/package against it once per
# component (core without FCL, libccd or pkg-config; safety; every component; ur when installed), checks
# that asking for a component the installation lacks or that does not exist fails with a message naming
# it, and builds the core consumer with the installed toothprep.pc through pkg-config.
file(STRINGS ${BINARY_DIR}/include/toothprep/version.hpp vline REGEX "define TOOTHPREP_VERSION_STRING")
string(REGEX MATCH "\"([0-9.]+)\"" _ "${vline}")
set(VERSION "${CMAKE_MATCH_1}")
file(REMOVE_RECURSE ${WORK_DIR})
# The `dev` install component: the headers, CMake config, pkg-config files and data (not the programs, so
# the test needs no CLI or driver built).
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${WORK_DIR}/prefix --component dev RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "install failed: ${rc}")
endif()
file(GLOB_RECURSE config "${WORK_DIR}/prefix/*/toothprepConfig.cmake")
get_filename_component(cmake_dir "${config}" DIRECTORY)
if(NOT EXISTS "${WORK_DIR}/prefix/include/toothprep/version.hpp")
  message(FATAL_ERROR "the install has no toothprep/version.hpp")
endif()

# consumer NAME COMPONENT [EXTRA CMAKE ARGS...]: configure, build and run; fails the test on any error.
function(consumer name component)
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/package -B ${WORK_DIR}/${name}
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_CXX_COMPILER=${CXX} -DCOMPONENT=${component} ${ARGN}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc)
    message(FATAL_ERROR "${name}: configuring the consumer against the installed package failed:\n${out}\n${err}")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/${name} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc)
    message(FATAL_ERROR "${name}: building the consumer failed:\n${out}\n${err}")
  endif()
  execute_process(COMMAND ${WORK_DIR}/${name}/consumer RESULT_VARIABLE rc OUTPUT_VARIABLE out)
  if(rc)
    message(FATAL_ERROR "${name}: the consumer ran but failed: ${rc}\n${out}")
  endif()
  message(STATUS "${name}: ${out}")
endfunction()

# consumer_fails NAME COMPONENT TEXT: configuring must fail and say TEXT.
function(consumer_fails name component text)
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/package -B ${WORK_DIR}/${name}
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_CXX_COMPILER=${CXX} -DCOMPONENT=${component}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc)
    message(FATAL_ERROR "${name}: find_package(toothprep COMPONENTS ${component}) should have failed")
  endif()
  string(FIND "${out}${err}" "${text}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${name}: the failure does not say '${text}':\n${out}\n${err}")
  endif()
  message(STATUS "${name}: refused as expected ('${text}')")
endfunction()

# The core with FCL, libccd and pkg-config made unfindable: it must not need them.
consumer(core core -DCMAKE_DISABLE_FIND_PACKAGE_fcl=ON -DCMAKE_DISABLE_FIND_PACKAGE_ccd=ON -DCMAKE_DISABLE_FIND_PACKAGE_PkgConfig=ON)
consumer(safety safety)
consumer(all "")
if(EXISTS "${cmake_dir}/toothprepUrTargets.cmake")
  consumer(ur ur)
else()
  consumer_fails(ur_absent ur "component 'ur' is not part of this installation")
endif()
consumer_fails(bogus bogus "'bogus' is not a toothprep component")

# pkg-config: the relocatable toothprep.pc of the install, for builds without CMake.
find_program(PKG_CONFIG pkg-config)
if(NOT PKG_CONFIG)
  message(FATAL_ERROR "pkg-config is not installed (Debian's pkg-config): the toothprep.pc check cannot run")
endif()
set(ENV{PKG_CONFIG_PATH} "${WORK_DIR}/prefix/share/pkgconfig")
execute_process(COMMAND ${PKG_CONFIG} --modversion toothprep OUTPUT_VARIABLE pc_version OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
if(rc OR NOT pc_version STREQUAL VERSION)
  message(FATAL_ERROR "pkg-config --modversion toothprep: '${pc_version}' (exit ${rc}), expected ${VERSION}")
endif()
execute_process(COMMAND ${PKG_CONFIG} --cflags --libs toothprep OUTPUT_VARIABLE pc_flags OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "pkg-config --cflags --libs toothprep failed")
endif()
separate_arguments(pc_flags UNIX_COMMAND "${pc_flags}")
execute_process(COMMAND ${CXX} -std=c++20 -O1 ${SOURCE_DIR}/tests/package/consumer_core.cpp -o ${WORK_DIR}/pc_consumer
  "-DEXPECTED_VERSION=\"${VERSION}\"" "-DBURS_JSON=\"${WORK_DIR}/prefix/share/toothprep/burs.json\"" ${pc_flags}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc)
  message(FATAL_ERROR "building with pkg-config's flags (${pc_flags}) failed:\n${err}")
endif()
execute_process(COMMAND ${WORK_DIR}/pc_consumer RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "the pkg-config consumer ran but failed: ${rc}")
endif()
execute_process(COMMAND ${PKG_CONFIG} --exists toothprep-safety RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "pkg-config finds no toothprep-safety")
endif()
message(STATUS "pkg-config: toothprep ${pc_version} builds and runs")
