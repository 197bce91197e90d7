# The firmware project `smc export CASE --target cortex-m3` writes. Build:
#   cmake -S . -B build -DCMAKE_TOOLCHAIN_FILE=cortex-m3/arm-none-eabi.cmake \
#         [-DSMC_PRECISION=float] [-DSMC_HOOKS=replay|pil|board] [-DSMC_SUBSYSTEM=i]
# (SMC_SUBSYSTEM: for a decentralised law, which subsystem's image; one build each)
#   cmake --build build
# It needs arm-none-eabi-gcc with newlib (Debian: gcc-arm-none-eabi,
# libnewlib-arm-none-eabi, libstdc++-arm-none-eabi-newlib) and Eigen's
# headers (libeigen3-dev; -DEIGEN3_INCLUDE_DIR=... elsewhere).
cmake_minimum_required(VERSION 3.20)
project(smc_firmware CXX)

set(SMC_PRECISION double CACHE STRING "the controller's arithmetic: double or float")
set_property(CACHE SMC_PRECISION PROPERTY STRINGS double float)
set(SMC_HOOKS replay CACHE STRING "replay (QEMU, a host run's controller tape), pil (QEMU, the closed loop of smc run --pil) or board (fill in src/hooks_board.cpp)")
set_property(CACHE SMC_HOOKS PROPERTY STRINGS replay pil board)
set(SMC_SUBSYSTEM 0 CACHE STRING "a decentralised law: the subsystem whose image this is (1..N, smc_case.hpp's kSubsystems); 0 for a centralised law")
set(EIGEN3_INCLUDE_DIR /usr/include/eigen3 CACHE PATH "Eigen's headers")
if(NOT SMC_PRECISION MATCHES "^(double|float)$")
  message(FATAL_ERROR "SMC_PRECISION = ${SMC_PRECISION}: choose double or float")
endif()
if(NOT SMC_HOOKS MATCHES "^(replay|pil|board)$")
  message(FATAL_ERROR "SMC_HOOKS = ${SMC_HOOKS}: choose replay, pil or board")
endif()
if(NOT SMC_SUBSYSTEM MATCHES "^(0|[1-9][0-9]*)$")
  message(FATAL_ERROR "SMC_SUBSYSTEM = ${SMC_SUBSYSTEM}: a subsystem number (1..N), or 0 for a centralised law")
endif()
if(NOT EXISTS ${EIGEN3_INCLUDE_DIR}/Eigen/Core)
  message(FATAL_ERROR "Eigen not found in ${EIGEN3_INCLUDE_DIR} (install libeigen3-dev or set EIGEN3_INCLUDE_DIR)")
endif()

add_executable(firmware src/main.cpp src/hooks_${SMC_HOOKS}.cpp cortex-m3/startup.cpp)
set_target_properties(firmware PROPERTIES SUFFIX .elf)
target_compile_features(firmware PRIVATE cxx_std_20)
target_include_directories(firmware PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/src
                           ${CMAKE_CURRENT_SOURCE_DIR}/cortex-m3 ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(firmware SYSTEM PRIVATE ${EIGEN3_INCLUDE_DIR})
# EIGEN_NO_MALLOC: Eigen asserts on any heap use; the controller has none.
target_compile_definitions(firmware PRIVATE SMC_REAL=${SMC_PRECISION} SMC_SUBSYSTEM=${SMC_SUBSYSTEM} EIGEN_NO_MALLOC NDEBUG)
target_compile_options(firmware PRIVATE -O2 -g -Wall -Wextra -fstack-usage)
target_link_options(firmware PRIVATE -T${CMAKE_CURRENT_SOURCE_DIR}/cortex-m3/lm3s6965.ld
                    -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/firmware.map -Wl,--print-memory-usage)
target_link_libraries(firmware PRIVATE m)

# libgcc's ARMv7-M double add and subtract (__aeabi_dadd, __aeabi_dsub, the
# hand-written ieee754-df.S) round some results wrongly: with operands of
# opposite signs, exponents 33 to 54 apart and the larger a power of two, the
# bits of the smaller operand's low word are folded into one sticky bit,
# and the 1-bit normalisation after the borrow then rounds on that sticky bit
# (-1 + 0x1.194f3b9ad4e27p-33 gives ...6b0d, not ...6b0c; docs/firmware.md).
# libgcc's generic soft-fp versions, which its ARMv6-M build uses (a Cortex-M3
# runs ARMv6-M code), round correctly: they are linked instead, and the
# ARMv7-M object's add and subtract are made weak so they yield to them.
option(SMC_CORRECT_DADD "link libgcc's correctly rounding soft-fp double add/sub" ON)
if(SMC_CORRECT_DADD)
  set(fix ${CMAKE_CURRENT_BINARY_DIR}/libgcc-dadd)
  file(MAKE_DIRECTORY ${fix})
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -mcpu=cortex-m0 -mthumb -print-libgcc-file-name
                  OUTPUT_VARIABLE libgcc_v6m OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -mcpu=cortex-m3 -mthumb -print-libgcc-file-name
                  OUTPUT_VARIABLE libgcc_v7m OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_AR} x ${libgcc_v6m} adddf3.o subdf3.o WORKING_DIRECTORY ${fix} RESULT_VARIABLE rc1)
  execute_process(COMMAND ${CMAKE_AR} x ${libgcc_v7m} _arm_addsubdf3.o WORKING_DIRECTORY ${fix} RESULT_VARIABLE rc2)
  execute_process(COMMAND ${CMAKE_OBJCOPY} --weaken-symbol=__aeabi_dadd --weaken-symbol=__adddf3
                          --weaken-symbol=__aeabi_dsub --weaken-symbol=__subdf3 _arm_addsubdf3.o arm_addsubdf3_weak.o
                  WORKING_DIRECTORY ${fix} RESULT_VARIABLE rc3)
  if(NOT rc1 EQUAL 0 OR NOT rc2 EQUAL 0 OR NOT rc3 EQUAL 0 OR NOT EXISTS ${fix}/adddf3.o)
    message(FATAL_ERROR "SMC_CORRECT_DADD: cannot extract adddf3.o/subdf3.o from ${libgcc_v6m} and _arm_addsubdf3.o "
                        "from ${libgcc_v7m} (set -DSMC_CORRECT_DADD=OFF to link libgcc as it is)")
  endif()
  target_sources(firmware PRIVATE ${fix}/adddf3.o ${fix}/subdf3.o ${fix}/arm_addsubdf3_weak.o)
endif()
