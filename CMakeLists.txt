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

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)

# toothprep::core - the header-only library: mesh, io, analysis, contact, planning, pose, simulation.
add_library(toothprep_core INTERFACE)
add_library(toothprep::core ALIAS toothprep_core)
set_target_properties(toothprep_core PROPERTIES EXPORT_NAME core)
target_include_directories(toothprep_core INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(toothprep_core INTERFACE Eigen3::Eigen Threads::Threads nlohmann_json::nlohmann_json)
target_compile_features(toothprep_core INTERFACE cxx_std_20)

# Clipper (libpolyclipping) is compiled code in Debian; the offset in planning/ needs it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(POLYCLIPPING REQUIRED IMPORTED_TARGET GLOBAL polyclipping)
target_link_libraries(toothprep_core INTERFACE PkgConfig::POLYCLIPPING)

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

install(TARGETS toothprep_core toothprep_safety EXPORT toothprepTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT toothprepTargets NAMESPACE toothprep:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/toothprep)
configure_package_config_file(cmake/toothprepConfig.cmake.in
  ${PROJECT_BINARY_DIR}/toothprepConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/toothprep)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/toothprepConfigVersion.cmake COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/toothprepConfig.cmake ${PROJECT_BINARY_DIR}/toothprepConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/toothprep)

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
