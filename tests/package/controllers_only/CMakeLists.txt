# A robot-side consumer: only formtune::controllers from an installed formtune.
# tests/package asserts that its compile and link lines name no Ceres,
# SUNDIALS, NLopt, yaml-cpp or MPI.
cmake_minimum_required(VERSION 3.22)
project(controllers_only LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(formtune 0.3 REQUIRED COMPONENTS controllers)
add_executable(controllers_only main.cpp)
target_link_libraries(controllers_only PRIVATE formtune::controllers)
