find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per library module: tests/<module>/*_test.cpp -> test_<module>.
# A module's tests mirror its headers one to one.
set(TOOTHPREP_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(TOOTHPREP_TEST_MODULES mesh io analysis contact planning pose safety simulation robot phantom design)
foreach(module IN LISTS TOOTHPREP_TEST_MODULES)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  if(NOT sources)
    continue()
  endif()
  add_executable(test_${module} ${sources})
  target_link_libraries(test_${module} PRIVATE toothprep::core GTest::gtest GTest::gtest_main toothprep_warnings)
  if(module STREQUAL "safety" OR module STREQUAL "pose")
    target_link_libraries(test_${module} PRIVATE toothprep::safety)
  endif()
  target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${module} PRIVATE TOOTHPREP_TEST_DATA="${TOOTHPREP_TEST_DATA}")
  gtest_discover_tests(test_${module} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
endforeach()
add_subdirectory(arch)

# The consumer project: install this build into a scratch prefix and build tests/package against it.
add_test(NAME package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_consumer
    -DCXX=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run_consumer.cmake)
set_tests_properties(package_consumer PROPERTIES LABELS package TIMEOUT 600)
