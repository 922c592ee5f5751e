# The image's flight code built for the host (x86-64, the system's g++): the same flight sources
# (flight_build.cmake) and printer.cpp in float and in double, so that tools/embedded_report.py can compare the QEMU run's numbers
# with the host's bit for bit and count the step's instructions with callgrind (docs/embedded.md).
#   cmake -S embedded/host -B build/embedded-host
cmake_minimum_required(VERSION 3.18)
project(vpflip_embedded_host LANGUAGES CXX)

include(${CMAKE_CURRENT_SOURCE_DIR}/../flight_build.cmake)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# The flight library's sources, the printer and the stack painting, compiled once for both runs
# (only flight_main.cpp depends on the scalar).
add_library(vpflip_flight_host_common OBJECT host_stack.cpp ${VPFLIP_FLIGHT_NOEXCEPT_SOURCES}
  ${CMAKE_CURRENT_SOURCE_DIR}/../printer.cpp)
# Without exceptions and RTTI, as on the target: the same code paths.
set(VPFLIP_HOST_FLAGS -fno-exceptions -fno-rtti -Wall -Wextra)
foreach(target vpflip_flight_host_common vpflip_flight_host vpflip_flight_host_double)
  if(NOT target STREQUAL vpflip_flight_host_common)
    add_executable(${target} host_main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/../flight_main.cpp
      $<TARGET_OBJECTS:vpflip_flight_host_common>)
  endif()
  target_link_libraries(${target} PRIVATE Eigen3::Eigen)
  vpflip_flight_arithmetic(${target})
  target_compile_options(${target} PRIVATE ${VPFLIP_HOST_FLAGS})
endforeach()
# The same flight in double: report.json's host_double_metrics and instructions_per_step_double.
target_compile_definitions(vpflip_flight_host_double PRIVATE VPFLIP_FLIGHT_DOUBLE)

# The float twin with the float functions from newlib's sources (../newlib_libm.cmake): its printed
# floats must equal those of the image built the same way (report.json's libm_src).
include(${CMAKE_CURRENT_SOURCE_DIR}/../newlib_libm.cmake)
if(VPFLIP_NEWLIB_LIBM_DIR)
  enable_language(C)
  vpflip_newlib_libm(vpflip_newlib_libm)
  add_executable(vpflip_flight_host_newlib host_main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/../flight_main.cpp
    $<TARGET_OBJECTS:vpflip_flight_host_common>)
  # Linked ahead of glibc's libm: the archive's sinf, expf, ... resolve the flight code's calls.
  target_link_libraries(vpflip_flight_host_newlib PRIVATE vpflip_newlib_libm Eigen3::Eigen)
  vpflip_flight_arithmetic(vpflip_flight_host_newlib)
  target_compile_options(vpflip_flight_host_newlib PRIVATE ${VPFLIP_HOST_FLAGS})
endif()
