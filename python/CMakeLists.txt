# The Python package `toothprep`: the pure-Python part (python/toothprep/: __init__.py, type stubs) and the
# pybind11 module toothprep._toothprep. Built here into build/python/toothprep/ (importable with
# PYTHONPATH=build/python), and by `pip install .` (setup.py drives this file for the active interpreter).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "toothprep: pybind11 was not found: install Debian's pybind11-dev (apt-get install pybind11-dev)")
endif()

set(TOOTHPREP_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/toothprep CACHE PATH "where the built package goes")
# The shipped bur catalogue, compiled into the module (toothprep.bur_catalogue(), Cutter('856-016')).
set(BURS_CPP ${CMAKE_CURRENT_BINARY_DIR}/bur_catalogue_json.cpp)
add_custom_command(OUTPUT ${BURS_CPP}
  COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/apps/toothprep/embed_asset.py ${TOOTHPREP_BUR_CATALOGUE} ${BURS_CPP} toothprep_bur_catalogue_json
  DEPENDS ${TOOTHPREP_BUR_CATALOGUE} ${PROJECT_SOURCE_DIR}/apps/toothprep/embed_asset.py
  COMMENT "Compiling the bur catalogue into the Python module")

file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(toothprep_python ${sources} ${BURS_CPP})
set_target_properties(toothprep_python PROPERTIES OUTPUT_NAME _toothprep LIBRARY_OUTPUT_DIRECTORY ${TOOTHPREP_PYTHON_PACKAGE_DIR})
target_link_libraries(toothprep_python PRIVATE toothprep::core toothprep::safety)

# The pure-Python files beside the module, so the build folder is an importable package.
file(GLOB package_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/toothprep/*)
foreach(f IN LISTS package_files)
  get_filename_component(name ${f} NAME)
  if(NOT name STREQUAL "__pycache__")
    configure_file(${f} ${TOOTHPREP_PYTHON_PACKAGE_DIR}/${name} COPYONLY)
  endif()
endforeach()
