# A downstream dental CAM project that uses an installed toothprep through find_package.
cmake_minimum_required(VERSION 3.25)
project(toothprep_consumer LANGUAGES CXX)
find_package(toothprep 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE toothprep::core toothprep::safety)
