# The Cortex-M7 test image (issue 15): built with the cross toolchain, run under QEMU's
# mps2-an500 by `make embedded` (docs/embedded.md).
#   cmake -S embedded -B build/embedded -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/cortex-m7.cmake
# Two parts, so that their sizes are told apart in the map file:
#   vpflip_embedded_flight  the flight code: flight_main.cpp and the flight library's sources
#   the image               the bring-up around it: startup, semihosting, output, stack painting
cmake_minimum_required(VERSION 3.18)
project(vpflip_embedded LANGUAGES CXX)

if(NOT CMAKE_CROSSCOMPILING)
  message(FATAL_ERROR "embedded/ builds only for the target: pass -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/cortex-m7.cmake")
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -O2, as the autopilots build their flight code; CMake's -O3 unrolls more for little gain on
# an in-order core and costs flash.
set(CMAKE_CXX_FLAGS_RELEASE "-O2")

# Eigen's headers are the same for every architecture: Debian's, found through Eigen's package.
# Its version file compares the pointer size with the host's, so it is checked here instead.
set(VPFLIP_HOST_SIZEOF_VOID_P ${CMAKE_SIZEOF_VOID_P})
unset(CMAKE_SIZEOF_VOID_P)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
set(CMAKE_SIZEOF_VOID_P ${VPFLIP_HOST_SIZEOF_VOID_P})

set(VPFLIP_REPO_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/..)

# The flight library's sources compiled into the image, listed one by one: only those that build
# without exceptions belong here (tools/embedded_probe.py says which do).
set(VPFLIP_EMBEDDED_LIBRARY_SOURCES)

add_library(vpflip_embedded_flight STATIC flight_main.cpp ${VPFLIP_EMBEDDED_LIBRARY_SOURCES})
target_include_directories(vpflip_embedded_flight PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR} ${VPFLIP_REPO_ROOT}/cpp/include ${VPFLIP_REPO_ROOT}/cpp/src)
target_link_libraries(vpflip_embedded_flight PRIVATE Eigen3::Eigen)
# EIGEN_NO_DEBUG: no eigen_assert (assert() would pull in newlib's stdio, and the flight code is
# release code). EIGEN_NO_MALLOC: any heap request Eigen makes asserts in a build with
# assertions; in this one the link is the check, for the image has no _sbrk.
# EIGEN_DONT_VECTORIZE: the M7 has no SIMD unit Eigen knows of; stated, not left to detection.
target_compile_definitions(vpflip_embedded_flight PRIVATE EIGEN_NO_DEBUG EIGEN_NO_MALLOC EIGEN_DONT_VECTORIZE)
# -Wdouble-promotion: the FPU is single precision, any double arithmetic is a library call.
# -fstack-usage and -fcallgraph-info=su: each function's frame (.su) and the call graph with the
# frames (.ci) beside each object, from which the report bounds the step's stack statically.
target_compile_options(vpflip_embedded_flight PRIVATE -Wall -Wextra -Wdouble-promotion
  -fstack-usage -fcallgraph-info=su)

add_executable(vpflip_m7.elf main.cpp startup.cpp semihosting.cpp printer.cpp stack_paint.cpp)
target_compile_options(vpflip_m7.elf PRIVATE -Wall -Wextra -Wdouble-promotion)
target_link_libraries(vpflip_m7.elf PRIVATE vpflip_embedded_flight)
set(VPFLIP_LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld)
target_link_options(vpflip_m7.elf PRIVATE -T${VPFLIP_LINKER_SCRIPT}
  -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/vpflip_m7.map -Wl,--print-memory-usage)
set_target_properties(vpflip_m7.elf PROPERTIES LINK_DEPENDS ${VPFLIP_LINKER_SCRIPT})
