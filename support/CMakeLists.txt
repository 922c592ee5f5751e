# Helpers for tests and benchmarks, never part of the flight libraries.
# vpflip_heap_counter: the counting allocator (replaces the global operator new and, on glibc,
#   interposes malloc); an OBJECT library so the replacement lands in the executable itself.
add_library(vpflip_heap_counter OBJECT src/heap_counter.cpp)
target_include_directories(vpflip_heap_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(vpflip_heap_counter PUBLIC cxx_std_17)

# vpflip_latency: the control-loop latency harness (vpflip/support/latency.hpp).
add_library(vpflip_latency STATIC src/latency.cpp)
add_library(vpflip::latency ALIAS vpflip_latency)
set_target_properties(vpflip_latency PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(vpflip_latency PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vpflip_latency PUBLIC vpflip::core)
target_compile_options(vpflip_latency PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
