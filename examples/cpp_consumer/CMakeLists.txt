# A separate project that embeds the installed vpflip core: no Python anywhere.
cmake_minimum_required(VERSION 3.18)
project(vpflip_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(vpflip 0.1 REQUIRED)
add_executable(vpflip_consumer main.cpp)
target_link_libraries(vpflip_consumer PRIVATE vpflip::core)
