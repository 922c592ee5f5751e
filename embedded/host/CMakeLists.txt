# The image's flight code built for the host (x86-64, the system's g++): the same flight sources
# (flight_build.cmake) and printer.cpp in float, so that tools/embedded_report.py can compare the QEMU run's numbers
# with the host's bit for bit and count the step's instructions with callgrind (docs/embedded.md).
#   cmake -S embedded/host -B build/embedded-host
cmake_minimum_required(VERSION 3.18)
project(vpflip_embedded_host LANGUAGES CXX)

include(${CMAKE_CURRENT_SOURCE_DIR}/../flight_build.cmake)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_executable(vpflip_flight_host host_main.cpp host_stack.cpp ${VPFLIP_FLIGHT_SOURCES}
  ${CMAKE_CURRENT_SOURCE_DIR}/../printer.cpp)
target_link_libraries(vpflip_flight_host PRIVATE Eigen3::Eigen)
vpflip_flight_arithmetic(vpflip_flight_host)
# Without exceptions and RTTI, as on the target: the same code paths.
target_compile_options(vpflip_flight_host PRIVATE -fno-exceptions -fno-rtti -Wall -Wextra)

# The same flight in double (VPFLIP_FLIGHT_DOUBLE): report.json's host_double_metrics and
# instructions_per_step_double.
add_executable(vpflip_flight_host_double host_main.cpp host_stack.cpp ${VPFLIP_FLIGHT_SOURCES}
  ${CMAKE_CURRENT_SOURCE_DIR}/../printer.cpp)
target_link_libraries(vpflip_flight_host_double PRIVATE Eigen3::Eigen)
vpflip_flight_arithmetic(vpflip_flight_host_double)
target_compile_definitions(vpflip_flight_host_double PRIVATE VPFLIP_FLIGHT_DOUBLE)
target_compile_options(vpflip_flight_host_double PRIVATE -fno-exceptions -fno-rtti -Wall -Wextra)
