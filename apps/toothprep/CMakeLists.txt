# The toothprep command-line planner.
find_package(CLI11 REQUIRED)

# three.js for the report's 3D view comes from the npm registry at set-up time (scripts/setup runs npm
# in apps/toothprep/web) and is inlined into every report, so report.html works offline.
set(THREE_JS ${CMAKE_CURRENT_SOURCE_DIR}/web/node_modules/three/build/three.cjs)
set(THREE_CPP ${CMAKE_CURRENT_BINARY_DIR}/three_js.cpp)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
if(EXISTS ${THREE_JS})
  add_custom_command(OUTPUT ${THREE_CPP}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/embed_asset.py ${THREE_JS} ${THREE_CPP} toothprep_three_js
    DEPENDS ${THREE_JS} ${CMAKE_CURRENT_SOURCE_DIR}/embed_asset.py
    COMMENT "Inlining three.js into the report generator")
  set(TOOTHPREP_HAVE_THREE 1)
else()
  message(WARNING "three.js not found at ${THREE_JS} (run scripts/setup): reports will have no 3D view")
  file(WRITE ${THREE_CPP} "#include <string_view>\nstd::string_view toothprep_three_js() { return {}; }\n")
  set(TOOTHPREP_HAVE_THREE 0)
endif()

# The bur catalogue (data/burs.json), compiled in so --bur works wherever the binary is.
set(BURS_CPP ${CMAKE_CURRENT_BINARY_DIR}/bur_catalogue_json.cpp)
add_custom_command(OUTPUT ${BURS_CPP}
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/embed_asset.py ${TOOTHPREP_BUR_CATALOGUE} ${BURS_CPP} toothprep_bur_catalogue_json
  DEPENDS ${TOOTHPREP_BUR_CATALOGUE} ${CMAKE_CURRENT_SOURCE_DIR}/embed_asset.py
  COMMENT "Compiling the bur catalogue into the CLI")

file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(toothprep ${sources} ${THREE_CPP} ${BURS_CPP})
target_link_libraries(toothprep PRIVATE toothprep::core toothprep::safety CLI11::CLI11 toothprep_warnings)
target_compile_definitions(toothprep PRIVATE TOOTHPREP_SAMPLE_DATA="${PROJECT_SOURCE_DIR}/tests/data")
set_source_files_properties(${THREE_CPP} PROPERTIES COMPILE_OPTIONS "-w")
install(TARGETS toothprep)

if(TOOTHPREP_BUILD_TESTS)
  add_test(NAME cli_end_to_end
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/cli_test.sh $<TARGET_FILE:toothprep> ${PROJECT_SOURCE_DIR}/tests/data ${CMAKE_CURRENT_BINARY_DIR}/cli_test
      ${PROJECT_SOURCE_DIR}/docs/cli.md)
  set_tests_properties(cli_end_to_end PROPERTIES LABELS cli TIMEOUT 900)
endif()
