# A downstream project that drives a UR arm through an installed toothprep: find_package with the `ur`
# component, link toothprep::ur (which brings toothprep::core).
cmake_minimum_required(VERSION 3.25)
project(toothprep_ur_consumer LANGUAGES CXX)
find_package(toothprep 0.1 REQUIRED COMPONENTS ur)
add_executable(ur_consumer consumer.cpp)
target_link_libraries(ur_consumer PRIVATE toothprep::ur)
