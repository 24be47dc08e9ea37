# apps/ur3e: the compiled UR3e driver — RTDE protocol and client (POSIX sockets), the RTDE
# RobotConnection, the loopback UR3e simulator, the reference executable and their tests.

add_library(toothprep_ur3e STATIC
  src/rtde_protocol.cpp
  src/net.cpp
  src/rtde_client.cpp
  src/rtde_connection.cpp
  src/ursim.cpp)
target_include_directories(toothprep_ur3e PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(toothprep_ur3e PUBLIC toothprep::core PRIVATE toothprep_warnings)

add_executable(toothprep-ursim ursim_main.cpp)
target_link_libraries(toothprep-ursim PRIVATE toothprep_ur3e toothprep_warnings)

add_executable(toothprep-ur3e ur3e_main.cpp)
target_link_libraries(toothprep-ur3e PRIVATE toothprep_ur3e toothprep_warnings)

install(TARGETS toothprep-ursim toothprep-ur3e RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(TOOTHPREP_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB ur3e_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*_test.cpp)
  add_executable(test_ur3e ${ur3e_test_sources} fuzz/rtde_parser_fuzz.cpp)
  target_link_libraries(test_ur3e PRIVATE toothprep_ur3e toothprep::core GTest::gtest GTest::gtest_main toothprep_warnings)
  target_include_directories(test_ur3e PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(test_ur3e PRIVATE TOOTHPREP_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
    TOOTHPREP_UR3E_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus")
  gtest_discover_tests(test_ur3e DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ur3e)

  # The binaries end to end: the simulator on free ports, the executable against it (loopback only).
  add_test(NAME ur3e_cli_dry_run
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tests/cli_test.sh $<TARGET_FILE:toothprep-ur3e> $<TARGET_FILE:toothprep-ursim>
            ${CMAKE_CURRENT_BINARY_DIR}/cli_test)
  set_tests_properties(ur3e_cli_dry_run PROPERTIES LABELS ur3e TIMEOUT 120)

  # libFuzzer target for the RTDE frame parser and decoders (clang only), run for a bounded time.
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_executable(fuzz_rtde_parser fuzz/rtde_parser_fuzz.cpp)
    target_compile_options(fuzz_rtde_parser PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(fuzz_rtde_parser PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(fuzz_rtde_parser PRIVATE toothprep::core toothprep_warnings)
    target_sources(fuzz_rtde_parser PRIVATE src/rtde_protocol.cpp)
    target_include_directories(fuzz_rtde_parser PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    add_test(NAME ur3e_fuzz_rtde_parser
      COMMAND fuzz_rtde_parser -max_total_time=20 -rss_limit_mb=1024 -seed=1
              ${CMAKE_CURRENT_BINARY_DIR}/fuzz_work ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus)
    set_tests_properties(ur3e_fuzz_rtde_parser PROPERTIES LABELS "ur3e;fuzz" TIMEOUT 120)
    file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fuzz_work)
  endif()
endif()
