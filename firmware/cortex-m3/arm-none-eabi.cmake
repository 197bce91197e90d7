# CMake toolchain file: Debian's arm-none-eabi-gcc (gcc-arm-none-eabi) with
# newlib (libnewlib-arm-none-eabi) for a Cortex-M3: Thumb-2, no FPU (float
# and double in software, libgcc), no exceptions, no RTTI, no heap.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR cortex-m3)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)  # no startup code for test programs
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(SMC_ARCH_FLAGS "-mcpu=cortex-m3 -mthumb")
set(CMAKE_C_FLAGS_INIT "${SMC_ARCH_FLAGS} -ffp-contract=off -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT
    "${SMC_ARCH_FLAGS} -ffp-contract=off -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti -fno-threadsafe-statics")
# --specs=nano.specs: newlib-nano's libc and libm; -nostartfiles: our own startup.
set(CMAKE_EXE_LINKER_FLAGS_INIT "${SMC_ARCH_FLAGS} --specs=nano.specs -nostartfiles -Wl,--gc-sections")
