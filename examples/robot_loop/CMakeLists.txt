# A project of its own that uses an installed formtune (docs/embedding.md):
#   cmake -S examples/robot_loop -B robot_loop-build -DCMAKE_PREFIX_PATH=/where/formtune/is
#   cmake --build robot_loop-build
#   robot_loop-build/robot_loop scenario.yaml
cmake_minimum_required(VERSION 3.22)
project(robot_loop LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# The controller for the robot side, the scenario reader and the simulated
# plant for this co-simulation.
find_package(formtune 0.3 REQUIRED COMPONENTS controllers simulation formats)

add_executable(robot_loop main.cpp)
target_link_libraries(robot_loop PRIVATE formtune::controllers formtune::formats)
