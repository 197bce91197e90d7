# A system of your own as a plug-in of an installed smc: a pendulum with
# uncertain friction and a bounded disturbance under the GRF SMC (5.27).
#
#   cmake -S examples/pendulum -B build/pendulum -DCMAKE_PREFIX_PATH=/path/to/smc/prefix
#   cmake --build build/pendulum
#   smc run examples/pendulum/pendulum.yaml --plugin build/pendulum/pendulum.smc.so
#   smc verify examples/pendulum/pendulum.yaml --plugin build/pendulum/pendulum.smc.so
#   smc export examples/pendulum/pendulum.yaml --plugin build/pendulum/pendulum.smc.so --out fw   (docs/firmware.md)
cmake_minimum_required(VERSION 3.25)
project(pendulum LANGUAGES CXX)

find_package(smc 0.1 REQUIRED)   # smc::cases and smc_add_system
# -> pendulum.smc.so; FIRMWARE: the bare-metal headers smc export puts in the firmware project
smc_add_system(pendulum SOURCES pendulum.cpp FIRMWARE pendulum_law.hpp pendulum_model.hpp)
