# An engineer's own system on an installed smc: a pendulum with uncertain
# friction and a bounded disturbance, its sliding function, an SMC law,
# a simulation and a check of the reaching condition over a state box.
#
#   cmake -S examples/pendulum -B build/pendulum -DCMAKE_PREFIX_PATH=/path/to/smc/prefix
#   cmake --build build/pendulum && build/pendulum/pendulum out.csv
cmake_minimum_required(VERSION 3.25)
project(pendulum LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(smc 0.1 REQUIRED)

add_executable(pendulum main.cpp)
target_link_libraries(pendulum PRIVATE smc::sim smc::design)
