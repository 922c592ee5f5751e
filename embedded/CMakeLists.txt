# The Cortex-M7 test image (issue 15): built with the cross toolchain, run under QEMU's
# mps2-an500 by `make embedded` (docs/embedded.md).
#   cmake -S embedded -B build/embedded -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/cortex-m7.cmake
# Two parts, so that their sizes are told apart in the map file:
#   vpflip_embedded_flight  the flight code (flight_build.cmake: flight_main.cpp and the flight
#                           library's sources)
#   the image               the bring-up around it: startup, semihosting, output, stack painting
cmake_minimum_required(VERSION 3.18)
project(vpflip_embedded LANGUAGES CXX)

if(NOT CMAKE_CROSSCOMPILING)
  message(FATAL_ERROR "embedded/ builds only for the target: pass -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/cortex-m7.cmake")
endif()

include(${CMAKE_CURRENT_SOURCE_DIR}/flight_build.cmake)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Eigen's headers are the same for every architecture: Debian's, found through Eigen's package
# (installed without a pointer size, so its version file accepts a 32-bit target).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_library(vpflip_embedded_flight STATIC ${VPFLIP_FLIGHT_SOURCES})
target_link_libraries(vpflip_embedded_flight PRIVATE Eigen3::Eigen)
vpflip_flight_arithmetic(vpflip_embedded_flight)
# EIGEN_NO_MALLOC: any heap request Eigen makes asserts in a build with assertions; in this one
# (EIGEN_NO_DEBUG) the link is the check, for the image has no _sbrk.
target_compile_definitions(vpflip_embedded_flight PRIVATE EIGEN_NO_MALLOC)
# -Wdouble-promotion: the FPU is single precision, any double arithmetic is a library call.
# -fstack-usage and -fcallgraph-info=su: each function's frame (.su) and the call graph with the
# frames (.ci) beside each object, from which the report bounds the step's stack statically.
target_compile_options(vpflip_embedded_flight PRIVATE -Wall -Wextra -Wdouble-promotion
  -fstack-usage -fcallgraph-info=su)

add_executable(vpflip_m7.elf main.cpp startup.cpp semihosting.cpp printer.cpp stack_paint.cpp
  no_heap.cpp)
target_compile_options(vpflip_m7.elf PRIVATE -Wall -Wextra -Wdouble-promotion)
target_link_libraries(vpflip_m7.elf PRIVATE vpflip_embedded_flight)
set(VPFLIP_LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld)
target_link_options(vpflip_m7.elf PRIVATE -T${VPFLIP_LINKER_SCRIPT}
  -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/vpflip_m7.map -Wl,--print-memory-usage)
set_target_properties(vpflip_m7.elf PROPERTIES LINK_DEPENDS ${VPFLIP_LINKER_SCRIPT})

# The self-test image: what the flip never reaches (each cold CARE method, GPGV, the SO(3) SDRE,
# Lee's controller, the tracker's forward step), run on the target; reported, not budgeted.
add_executable(vpflip_m7_selftest.elf selftest_main.cpp startup.cpp semihosting.cpp printer.cpp
  stack_paint.cpp no_heap.cpp)
target_compile_options(vpflip_m7_selftest.elf PRIVATE -Wall -Wextra -Wdouble-promotion)
target_link_libraries(vpflip_m7_selftest.elf PRIVATE vpflip_embedded_flight Eigen3::Eigen)
vpflip_flight_arithmetic(vpflip_m7_selftest.elf)
target_link_options(vpflip_m7_selftest.elf PRIVATE -T${VPFLIP_LINKER_SCRIPT})
set_target_properties(vpflip_m7_selftest.elf PROPERTIES LINK_DEPENDS ${VPFLIP_LINKER_SCRIPT})

# The same image with the float functions compiled from newlib's sources as the host twin compiles
# them (newlib_libm.cmake): the bit-for-bit comparison with the host. The image above, with the
# toolchain's prebuilt libm, is the one measured.
include(${CMAKE_CURRENT_SOURCE_DIR}/newlib_libm.cmake)
if(VPFLIP_NEWLIB_LIBM_DIR)
  enable_language(C)
  vpflip_newlib_libm(vpflip_newlib_libm)
  add_executable(vpflip_m7_libm_src.elf main.cpp startup.cpp semihosting.cpp printer.cpp
    stack_paint.cpp no_heap.cpp)
  target_compile_options(vpflip_m7_libm_src.elf PRIVATE -Wall -Wextra -Wdouble-promotion)
  target_link_libraries(vpflip_m7_libm_src.elf PRIVATE vpflip_embedded_flight vpflip_newlib_libm)
  target_link_options(vpflip_m7_libm_src.elf PRIVATE -T${VPFLIP_LINKER_SCRIPT})
  set_target_properties(vpflip_m7_libm_src.elf PROPERTIES LINK_DEPENDS ${VPFLIP_LINKER_SCRIPT})
endif()
