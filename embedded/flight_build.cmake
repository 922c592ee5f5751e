# What the two builds of the flight code share, the M7 image's (embedded/CMakeLists.txt) and the
# host's (embedded/host): the sources, the language, the optimisation and the arithmetic, so that
# the target's float results can equal the host's bit for bit (tools/embedded_report.py checks).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -O2, as the autopilots build their flight code; CMake's -O3 unrolls more for little gain on
# an in-order core and costs flash.
set(CMAKE_CXX_FLAGS_RELEASE "-O2")

get_filename_component(VPFLIP_REPO_ROOT ${CMAKE_CURRENT_LIST_DIR}/.. ABSOLUTE)
# The flight code: flight_main.cpp and the flight library's sources, listed one by one: only those
# that build without exceptions belong here (make embedded-probe says which do).
include(${VPFLIP_REPO_ROOT}/cmake/flight_sources.cmake)
list(TRANSFORM VPFLIP_FLIGHT_NOEXCEPT_SOURCES PREPEND ${VPFLIP_REPO_ROOT}/cpp/src/)
set(VPFLIP_FLIGHT_SOURCES ${CMAKE_CURRENT_LIST_DIR}/flight_main.cpp ${VPFLIP_FLIGHT_NOEXCEPT_SOURCES})
set(VPFLIP_FLIGHT_INCLUDE_DIRS ${CMAKE_CURRENT_LIST_DIR} ${VPFLIP_REPO_ROOT}/cpp/include ${VPFLIP_REPO_ROOT}/cpp/src)

# EIGEN_NO_DEBUG: no eigen_assert (on the target assert() would pull in newlib's stdio; the flight
# code is release code). EIGEN_DONT_VECTORIZE: the M7 has no SIMD unit Eigen uses, and on the host
# Eigen's SSE kernels would sum in another order than the scalar code and change the last bits.
# -ffp-contract=off: no fused multiply-add on either side.
function(vpflip_flight_arithmetic target)
  target_include_directories(${target} PRIVATE ${VPFLIP_FLIGHT_INCLUDE_DIRS})
  # VPFLIP_FLIGHT_SIZES_ONLY: the CARE's 6x3 instantiations only (riccati/care_internal.hpp).
  target_compile_definitions(${target} PRIVATE EIGEN_NO_DEBUG EIGEN_DONT_VECTORIZE
                             VPFLIP_FLIGHT_SIZES_ONLY)
  target_compile_options(${target} PRIVATE -ffp-contract=off)
endfunction()
