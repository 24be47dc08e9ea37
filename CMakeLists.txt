cmake_minimum_required(VERSION 3.25)
project(toothprep VERSION 0.1.0 DESCRIPTION "Coverage planning for robotic full-crown tooth preparation" LANGUAGES CXX)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(TOOTHPREP_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(TOOTHPREP_BUILD_APPS "Build the CLI and the UR3e driver" ${PROJECT_IS_TOP_LEVEL})
option(TOOTHPREP_BUILD_EXAMPLES "Build the examples" ${PROJECT_IS_TOP_LEVEL})
option(TOOTHPREP_BUILD_BENCHMARKS "Build the Google Benchmark suite" ${PROJECT_IS_TOP_LEVEL})
option(TOOTHPREP_BUILD_PYTHON "Build the pybind11 module" ${PROJECT_IS_TOP_LEVEL})

option(TOOTHPREP_SANITIZE "Build our own targets with AddressSanitizer and UBSan" OFF)
if(TOOTHPREP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

list(PREPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)
# Clipper (Debian's libpolyclipping-dev) is compiled code; the offset in planning/ needs it. Found by
# cmake/FindPolyclipping.cmake, which is installed with the package so consumers need no pkg-config.
find_package(Polyclipping REQUIRED)

# toothprep/version.hpp, generated from the project version (one source for C++, Python and the CLI).
set(TOOTHPREP_GENERATED_INCLUDE ${PROJECT_BINARY_DIR}/include)
configure_file(cmake/version.hpp.in ${TOOTHPREP_GENERATED_INCLUDE}/toothprep/version.hpp @ONLY)

# toothprep::core - the header-only library: mesh, io, analysis, contact, planning, pose, simulation.
add_library(toothprep_core INTERFACE)
add_library(toothprep::core ALIAS toothprep_core)
set_target_properties(toothprep_core PROPERTIES EXPORT_NAME core)
target_include_directories(toothprep_core INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${TOOTHPREP_GENERATED_INCLUDE}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(toothprep_core INTERFACE Eigen3::Eigen Threads::Threads nlohmann_json::nlohmann_json Polyclipping::polyclipping)
target_compile_features(toothprep_core INTERFACE cxx_std_20)

# toothprep::safety - explicit collision checks; the only part that needs FCL and libccd.
find_package(fcl 0.6 REQUIRED)
find_package(ccd REQUIRED)
add_library(toothprep_safety INTERFACE)
add_library(toothprep::safety ALIAS toothprep_safety)
set_target_properties(toothprep_safety PROPERTIES EXPORT_NAME safety)
target_link_libraries(toothprep_safety INTERFACE toothprep_core fcl ccd)

# Warnings for our own compiled code only; never forced on consumers.
add_library(toothprep_warnings INTERFACE)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(toothprep_warnings INTERFACE -Wall -Wextra -Wpedantic -Wconversion -Wno-sign-conversion)
endif()

# The shipped data: the bur catalogue (data/burs.json) and the handpiece models.
set(TOOTHPREP_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/toothprep)
set(TOOTHPREP_BUR_CATALOGUE ${PROJECT_SOURCE_DIR}/data/burs.json)
install(FILES ${TOOTHPREP_BUR_CATALOGUE} DESTINATION ${TOOTHPREP_INSTALL_DATADIR} COMPONENT dev)
install(DIRECTORY data/handpiece DESTINATION ${TOOTHPREP_INSTALL_DATADIR} COMPONENT dev)

if(TOOTHPREP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TOOTHPREP_BUILD_APPS AND EXISTS ${PROJECT_SOURCE_DIR}/apps/CMakeLists.txt)
  add_subdirectory(apps)
endif()
if(TOOTHPREP_BUILD_EXAMPLES AND EXISTS ${PROJECT_SOURCE_DIR}/examples/CMakeLists.txt)
  add_subdirectory(examples)
endif()
if(TOOTHPREP_BUILD_BENCHMARKS AND EXISTS ${PROJECT_SOURCE_DIR}/benchmarks/CMakeLists.txt)
  add_subdirectory(benchmarks)
endif()
if(TOOTHPREP_BUILD_PYTHON AND EXISTS ${PROJECT_SOURCE_DIR}/python/CMakeLists.txt)
  add_subdirectory(python)
endif()

# The installed package, one export per component (cmake/toothprepConfig.cmake.in): a consumer of
# toothprep::core needs neither FCL nor pkg-config. Everything a C++ consumer needs (headers, CMake
# config, pkg-config files, data) is the install component `dev`: `cmake --install build --component dev`
# installs it without the programs. `ur` is a component when the build defines the
# toothprep::ur target (the UR driver).
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
install(FILES ${TOOTHPREP_GENERATED_INCLUDE}/toothprep/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/toothprep COMPONENT dev)
set(TOOTHPREP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/toothprep)
install(TARGETS toothprep_core EXPORT toothprepCoreTargets COMPONENT dev)
install(EXPORT toothprepCoreTargets NAMESPACE toothprep:: DESTINATION ${TOOTHPREP_CMAKE_DIR} COMPONENT dev)
install(TARGETS toothprep_safety EXPORT toothprepSafetyTargets COMPONENT dev)
install(EXPORT toothprepSafetyTargets NAMESPACE toothprep:: DESTINATION ${TOOTHPREP_CMAKE_DIR} COMPONENT dev)
set(TOOTHPREP_COMPONENTS core safety)
set(TOOTHPREP_UR_NEEDS "")
if(TARGET toothprep::ur)
  get_target_property(_ur toothprep::ur ALIASED_TARGET)
  if(NOT _ur)
    set(_ur toothprep::ur)
  endif()
  set_target_properties(${_ur} PROPERTIES EXPORT_NAME ur)
  # The driver may build on the collision checks: then `ur` loads `safety` too.
  get_target_property(_ur_links ${_ur} LINK_LIBRARIES)
  get_target_property(_ur_iface ${_ur} INTERFACE_LINK_LIBRARIES)
  if("${_ur_links};${_ur_iface}" MATCHES "toothprep(_|::)safety")
    set(TOOTHPREP_UR_NEEDS safety)
  endif()
  install(TARGETS ${_ur} EXPORT toothprepUrTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT toothprepUrTargets NAMESPACE toothprep:: DESTINATION ${TOOTHPREP_CMAKE_DIR} COMPONENT dev)
  list(APPEND TOOTHPREP_COMPONENTS ur)
endif()
configure_package_config_file(cmake/toothprepConfig.cmake.in
  ${PROJECT_BINARY_DIR}/toothprepConfig.cmake
  INSTALL_DESTINATION ${TOOTHPREP_CMAKE_DIR}
  PATH_VARS TOOTHPREP_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/toothprepConfigVersion.cmake COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/toothprepConfig.cmake ${PROJECT_BINARY_DIR}/toothprepConfigVersion.cmake
  cmake/FindPolyclipping.cmake DESTINATION ${TOOTHPREP_CMAKE_DIR} COMPONENT dev)

# pkg-config files (relocatable: the prefix is found from the file's own folder).
set(TOOTHPREP_PC_DIR ${CMAKE_INSTALL_DATADIR}/pkgconfig)
file(RELATIVE_PATH TOOTHPREP_PC_TO_PREFIX /prefix/${TOOTHPREP_PC_DIR} /prefix)
configure_file(cmake/toothprep.pc.in ${PROJECT_BINARY_DIR}/toothprep.pc @ONLY)
configure_file(cmake/toothprep-safety.pc.in ${PROJECT_BINARY_DIR}/toothprep-safety.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/toothprep.pc ${PROJECT_BINARY_DIR}/toothprep-safety.pc DESTINATION ${TOOTHPREP_PC_DIR} COMPONENT dev)
