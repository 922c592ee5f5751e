# A separate project that embeds the installed vpflip flight library: no Python and no
# SUNDIALS anywhere (vpflip::control and vpflip::flight need Eigen only; `make consumer-test`
# checks the link).
cmake_minimum_required(VERSION 3.18)
project(vpflip_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(vpflip 0.1 REQUIRED COMPONENTS control flight)
add_executable(vpflip_consumer main.cpp)
target_link_libraries(vpflip_consumer PRIVATE vpflip::control)
# As a flight computer's build: vpflip::flight, and this program, without exceptions or RTTI.
add_executable(vpflip_flight_consumer flight_main.cpp)
target_link_libraries(vpflip_flight_consumer PRIVATE vpflip::flight)
target_compile_options(vpflip_flight_consumer PRIVATE -fno-exceptions -fno-rtti)
