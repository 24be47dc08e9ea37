# Each examples/<name>.cpp is a small program showing one use of the library.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src IN LISTS sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(example_${name} ${src})
  target_link_libraries(example_${name} PRIVATE toothprep::core toothprep::safety toothprep_warnings)
endforeach()
