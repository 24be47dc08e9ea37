# The arch sweep (label `arch`): every tooth of both bundled real arches and phantom whole teeth with
# roots, designed, planned, checked by the safety gate (safety::plan_safety) and simulated (tests/arch/sweep.hpp); and
# `arch_validation`, the driver behind scripts/validation (docs/validation.md) and scripts/campaign.
# Minutes of work in Release: the sweep is not registered in sanitizer builds.
add_executable(test_arch arch_sweep_test.cpp)
target_link_libraries(test_arch PRIVATE toothprep::safety toothprep_test_data GTest::gtest GTest::gtest_main toothprep_warnings)
target_include_directories(test_arch PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
if(NOT TOOTHPREP_SANITIZE)
  gtest_discover_tests(test_arch DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES LABELS arch TIMEOUT 1200)
endif()

add_executable(arch_validation validation_main.cpp)
target_link_libraries(arch_validation PRIVATE toothprep::safety toothprep_test_data toothprep_warnings)
target_include_directories(arch_validation PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
