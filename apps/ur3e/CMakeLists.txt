# apps/ur3e: the compiled UR driver — RTDE protocol and client (POSIX sockets), the primary-interface
# calibration reader, the dashboard client, the RTDE RobotConnection, the loopback UR simulator, the
# reference executable and their tests. The library installs as the `ur` component (toothprep::ur).

find_package(CLI11 REQUIRED)

add_library(toothprep_ur STATIC
  src/rtde_protocol.cpp
  src/net.cpp
  src/rtde_client.cpp
  src/rtde_connection.cpp
  src/primary_protocol.cpp
  src/dashboard.cpp
  src/ursim.cpp)
add_library(toothprep::ur ALIAS toothprep_ur)
set_target_properties(toothprep_ur PROPERTIES EXPORT_NAME ur POSITION_INDEPENDENT_CODE ON)
target_include_directories(toothprep_ur PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(toothprep_ur PUBLIC toothprep::core PRIVATE $<BUILD_INTERFACE:toothprep_warnings>)
target_compile_features(toothprep_ur PUBLIC cxx_std_20)

add_executable(toothprep-ursim ursim_main.cpp)
target_link_libraries(toothprep-ursim PRIVATE toothprep_ur CLI11::CLI11 toothprep_warnings)
target_compile_definitions(toothprep-ursim PRIVATE TOOTHPREP_VERSION="${PROJECT_VERSION}")

add_executable(toothprep-ur3e ur3e_main.cpp)
target_link_libraries(toothprep-ur3e PRIVATE toothprep_ur CLI11::CLI11 toothprep_warnings)
target_compile_definitions(toothprep-ur3e PRIVATE TOOTHPREP_VERSION="${PROJECT_VERSION}")

install(TARGETS toothprep-ursim toothprep-ur3e RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT ur)
install(TARGETS toothprep_ur EXPORT toothprepUrTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT ur)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT ur)
install(EXPORT toothprepUrTargets NAMESPACE toothprep:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/toothprep COMPONENT ur)

if(TOOTHPREP_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB ur3e_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*_test.cpp)
  add_executable(test_ur3e ${ur3e_test_sources} fuzz/rtde_parser_fuzz.cpp fuzz/primary_parser_fuzz.cpp)
  target_link_libraries(test_ur3e PRIVATE toothprep_ur toothprep::core GTest::gtest GTest::gtest_main toothprep_warnings)
  target_include_directories(test_ur3e PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(test_ur3e PRIVATE TOOTHPREP_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
    TOOTHPREP_UR3E_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus")
  gtest_discover_tests(test_ur3e DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ur3e)

  # The binaries end to end: the simulator on free ports, the executable against it (loopback only).
  add_test(NAME ur3e_cli_dry_run
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tests/cli_test.sh $<TARGET_FILE:toothprep-ur3e> $<TARGET_FILE:toothprep-ursim>
            ${CMAKE_CURRENT_BINARY_DIR}/cli_test)
  set_tests_properties(ur3e_cli_dry_run PROPERTIES LABELS ur3e TIMEOUT 120)

  # The installed `ur` component: install this build into a scratch prefix and build a consumer that
  # finds toothprep with COMPONENTS ur and drives the simulator through the installed library.
  add_test(NAME ur_package_consumer
    COMMAND ${CMAKE_COMMAND}
      -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/tests/package -DBINARY_DIR=${PROJECT_BINARY_DIR}
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/ur_package_consumer -DCXX=${CMAKE_CXX_COMPILER}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/package/run_consumer.cmake)
  set_tests_properties(ur_package_consumer PROPERTIES LABELS package TIMEOUT 600)

  # libFuzzer targets for the RTDE frame parser and decoders and for the primary-interface parser
  # (clang only), each run for a bounded time.
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_executable(fuzz_rtde_parser fuzz/rtde_parser_fuzz.cpp)
    add_executable(fuzz_primary_parser fuzz/primary_parser_fuzz.cpp src/primary_protocol.cpp src/net.cpp)
    target_compile_definitions(fuzz_primary_parser PRIVATE TOOTHPREP_FUZZ_PRIMARY_MAIN)
    foreach(fz fuzz_rtde_parser fuzz_primary_parser)
      target_compile_options(${fz} PRIVATE -fsanitize=fuzzer,address,undefined)
      target_link_options(${fz} PRIVATE -fsanitize=fuzzer,address,undefined)
      target_link_libraries(${fz} PRIVATE toothprep::core toothprep_warnings)
      target_sources(${fz} PRIVATE src/rtde_protocol.cpp)
      target_include_directories(${fz} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    endforeach()
    add_test(NAME ur3e_fuzz_rtde_parser
      COMMAND fuzz_rtde_parser -max_total_time=20 -rss_limit_mb=1024 -seed=1
              ${CMAKE_CURRENT_BINARY_DIR}/fuzz_work ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus)
    add_test(NAME ur3e_fuzz_primary_parser
      COMMAND fuzz_primary_parser -max_total_time=5 -rss_limit_mb=1024 -seed=1
              ${CMAKE_CURRENT_BINARY_DIR}/fuzz_primary_work ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/primary_corpus)
    set_tests_properties(ur3e_fuzz_rtde_parser ur3e_fuzz_primary_parser PROPERTIES LABELS "ur3e;fuzz" TIMEOUT 120)
    file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fuzz_work ${CMAKE_CURRENT_BINARY_DIR}/fuzz_primary_work)
  endif()
endif()
