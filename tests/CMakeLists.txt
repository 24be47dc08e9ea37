find_package(GTest REQUIRED)
include(GoogleTest)

# Where the tests find tests/data: the checkout's path is compiled into one small library;
# every test file sees the same TOOTHPREP_TEST_DATA=toothprep_test_data_dir() in every checkout,
# so ccache hits across checkouts (see support/test_data.hpp).
add_library(toothprep_test_data STATIC support/test_data.cpp)
target_include_directories(toothprep_test_data PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(toothprep_test_data PRIVATE TOOTHPREP_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
target_compile_definitions(toothprep_test_data INTERFACE "TOOTHPREP_TEST_DATA=toothprep_test_data_dir()")
if(MSVC)
  target_compile_options(toothprep_test_data INTERFACE /FI${CMAKE_CURRENT_SOURCE_DIR}/support/test_data.hpp)
else()
  target_compile_options(toothprep_test_data INTERFACE -include ${CMAKE_CURRENT_SOURCE_DIR}/support/test_data.hpp)
endif()

# Unity builds: each test executable is compiled as one translation unit, so the library headers a
# module's tests share are parsed, instantiated and optimised once per module instead of once per
# file. Names at namespace scope (anonymous namespaces included) must therefore be unique within a
# module's test files. OFF compiles every file on its own.
option(TOOTHPREP_TEST_UNITY_BUILD "Compile each test executable as one translation unit" ON)

# One test executable per library module: tests/<module>/*_test.cpp -> test_<module>.
# A module's tests mirror its headers one to one.
set(TOOTHPREP_TEST_MODULES mesh io analysis contact planning pose safety simulation robot phantom design)
foreach(module IN LISTS TOOTHPREP_TEST_MODULES)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  if(NOT sources)
    continue()
  endif()
  add_executable(test_${module} ${sources})
  target_link_libraries(test_${module} PRIVATE toothprep::core toothprep_test_data GTest::gtest GTest::gtest_main toothprep_warnings)
  if(module STREQUAL "safety" OR module STREQUAL "pose")
    target_link_libraries(test_${module} PRIVATE toothprep::safety)
  endif()
  set_target_properties(test_${module} PROPERTIES UNITY_BUILD ${TOOTHPREP_TEST_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 0)
  gtest_discover_tests(test_${module} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
endforeach()

# ---- The readers of user files under fuzzing (tests/fuzz) ----------------------------------------
# One harness per reader. test_fuzz replays every harness over its seed corpus in every build. With
# TOOTHPREP_FUZZ=ON (clang), each harness is also a libFuzzer target fuzz_<reader>, run as the test
# fuzz_<reader> for TOOTHPREP_FUZZ_SECONDS under AddressSanitizer and UBSan: a crash, sanitizer
# report, leak or hang fails it.
set(TOOTHPREP_FUZZ_READERS stl ply obj handpiece registration toolpath_json toolpath_csv)
set(fuzz_harnesses)
foreach(reader IN LISTS TOOTHPREP_FUZZ_READERS)
  list(APPEND fuzz_harnesses ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/${reader}_fuzz.cpp)
endforeach()
add_executable(test_fuzz fuzz/fuzz_corpus_test.cpp ${fuzz_harnesses})
target_link_libraries(test_fuzz PRIVATE toothprep::core toothprep_test_data GTest::gtest GTest::gtest_main toothprep_warnings)
set_target_properties(test_fuzz PROPERTIES UNITY_BUILD ${TOOTHPREP_TEST_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 0)
gtest_discover_tests(test_fuzz DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fuzz)

option(TOOTHPREP_FUZZ "Build the libFuzzer reader harnesses (clang) and run each as a test" OFF)
set(TOOTHPREP_FUZZ_SECONDS 60 CACHE STRING "Seconds each libFuzzer reader harness runs as a test")
option(TOOTHPREP_FUZZ_COVERAGE "Instrument the libFuzzer harnesses for source-based coverage (scripts/fuzz)" OFF)
if(TOOTHPREP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TOOTHPREP_FUZZ needs clang (libFuzzer); configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  foreach(reader IN LISTS TOOTHPREP_FUZZ_READERS)
    set(main ${CMAKE_CURRENT_BINARY_DIR}/fuzz/${reader}_main.cpp)
    file(CONFIGURE OUTPUT ${main} CONTENT
      "#include \"fuzz/fuzz_check.hpp\"\nextern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t* d, std::size_t n) { return toothprep_fuzz::${reader}(d, n); }\n")
    add_executable(fuzz_${reader} fuzz/${reader}_fuzz.cpp ${main})
    target_include_directories(fuzz_${reader} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(fuzz_${reader} PRIVATE toothprep::core toothprep_warnings)
    if(TOOTHPREP_FUZZ_COVERAGE)
      target_compile_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer -fprofile-instr-generate -fcoverage-mapping)
      target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer -fprofile-instr-generate)
    else()
      target_compile_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
      target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer,address,undefined)
    endif()
    set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${reader})
    if(reader MATCHES "^(stl|ply|obj)$")
      list(APPEND seeds ${CMAKE_CURRENT_SOURCE_DIR}/data/bad)
    endif()
    add_test(NAME fuzz_${reader}
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzzer.sh $<TARGET_FILE:fuzz_${reader}> ${TOOTHPREP_FUZZ_SECONDS}
              ${CMAKE_CURRENT_BINARY_DIR}/fuzz/${reader} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/dict/${reader}.dict ${seeds})
    math(EXPR limit "${TOOTHPREP_FUZZ_SECONDS} + 120")
    set_tests_properties(fuzz_${reader} PROPERTIES LABELS "fuzz;fuzz_run" TIMEOUT ${limit})
  endforeach()
endif()

# The consumer project: install this build into a scratch prefix and build tests/package against it.
add_test(NAME package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_consumer
    -DCXX=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run_consumer.cmake)
set_tests_properties(package_consumer PROPERTIES LABELS package TIMEOUT 600)
