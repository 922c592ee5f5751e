# Cross-compiling for a Cortex-M7 with its single-precision FPU (an STM32H7-class flight computer;
# under emulation QEMU's mps2-an500), with Debian's GCC arm-none-eabi and newlib-nano.
# Used by embedded/CMakeLists.txt: cmake -S embedded -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/cortex-m7.cmake
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy)
set(CMAKE_SIZE arm-none-eabi-size)
# A bare-metal compiler cannot link a test program without a linker script: CMake's compiler
# check builds a static library instead.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# The core and its FPU: fpv5-sp-d16 is the M7's single-precision unit (the H7's is -dp; sp keeps
# the image honest for both: any double arithmetic becomes a libgcc call that shows in the map).
# Hard-float ABI: float arguments in s0-s15, as every autopilot's build does.
set(VPFLIP_M7_CPU_FLAGS "-mcpu=cortex-m7 -mfpu=fpv5-sp-d16 -mfloat-abi=hard -mthumb")
# No exceptions, no RTTI (the flight code reports errors by status), no thread-safe statics (no
# threads before the RTOS; they would pull in __cxa_guard_*). Sections per function and datum so
# that --gc-sections drops what the step never reaches. -ffp-contract=off: no fused multiply-add,
# as in the host's ISO C++17 build, so that the target's float results can equal the host's bit
# for bit. -fno-math-errno: sqrtf is the FPU's vsqrt.f32, not a library call that sets errno.
set(VPFLIP_M7_CXX_FLAGS "-fno-exceptions -fno-rtti -fno-threadsafe-statics -ffunction-sections -fdata-sections -ffp-contract=off -fno-math-errno")

set(CMAKE_C_FLAGS_INIT "${VPFLIP_M7_CPU_FLAGS} -ffunction-sections -fdata-sections -ffp-contract=off -fno-math-errno")
set(CMAKE_CXX_FLAGS_INIT "${VPFLIP_M7_CPU_FLAGS} ${VPFLIP_M7_CXX_FLAGS}")
set(CMAKE_ASM_FLAGS_INIT "${VPFLIP_M7_CPU_FLAGS}")
# newlib-nano, and no start files: embedded/startup.cpp is the reset path. No syscall stubs
# either (neither nosys.specs nor rdimon.specs): anything that would need _sbrk (malloc), _write
# (stdio) or _kill (abort) fails to link, which is the proof the image has no heap and no stdio.
set(CMAKE_EXE_LINKER_FLAGS_INIT "--specs=nano.specs -nostartfiles -Wl,--gc-sections")

# Programs run on the build machine; headers and libraries come from the cross toolchain, except
# Eigen's headers (architecture independent), found through its CMake package.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
