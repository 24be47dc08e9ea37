# A downstream project that uses an installed toothprep through find_package, one component at a time:
#   -DCOMPONENT=core    find_package(toothprep COMPONENTS core): Eigen, nlohmann_json, Clipper only
#   -DCOMPONENT=safety  find_package(toothprep COMPONENTS safety): core + FCL and libccd
#   -DCOMPONENT=ur      find_package(toothprep COMPONENTS ur): the UR driver
#   (unset)             find_package(toothprep): every installed component
cmake_minimum_required(VERSION 3.25)
project(toothprep_consumer LANGUAGES CXX)
set(COMPONENT "" CACHE STRING "the toothprep component to use (core, safety, ur; empty: all)")
if(COMPONENT)
  find_package(toothprep 0.1 REQUIRED COMPONENTS ${COMPONENT})
else()
  find_package(toothprep 0.1 REQUIRED)
endif()

if(COMPONENT STREQUAL "core")
  # The core must come without FCL, libccd or pkg-config (run_consumer.cmake also disables finding them).
  foreach(t IN ITEMS fcl ccd toothprep::safety PkgConfig::POLYCLIPPING)
    if(TARGET ${t})
      message(FATAL_ERROR "find_package(toothprep COMPONENTS core) defined ${t}")
    endif()
  endforeach()
  if(COMMAND pkg_check_modules)
    message(FATAL_ERROR "find_package(toothprep COMPONENTS core) loaded pkg-config")
  endif()
  add_executable(consumer consumer_core.cpp)
  target_link_libraries(consumer PRIVATE toothprep::core)
elseif(COMPONENT STREQUAL "ur")
  add_executable(consumer consumer_ur.cpp)
  target_link_libraries(consumer PRIVATE toothprep::ur)
else()
  add_executable(consumer consumer.cpp)
  target_link_libraries(consumer PRIVATE toothprep::core toothprep::safety)
endif()
if(NOT EXISTS "${toothprep_DATA_DIR}/burs.json")
  message(FATAL_ERROR "toothprep_DATA_DIR (${toothprep_DATA_DIR}) has no burs.json")
endif()
target_compile_definitions(consumer PRIVATE EXPECTED_VERSION="${toothprep_VERSION}" BURS_JSON="${toothprep_DATA_DIR}/burs.json")
