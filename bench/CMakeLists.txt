# Google Benchmark suite (Debian's libbenchmark-dev). Every bench/bench_*.cpp is one part of
# vpflip_bench; run it with `make bench` or build/<dir>/bench/vpflip_bench.
find_package(benchmark REQUIRED)
file(GLOB VPFLIP_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(vpflip_bench ${VPFLIP_BENCH_SOURCES})
target_link_libraries(vpflip_bench PRIVATE vpflip::core benchmark::benchmark_main)

# Control-loop latency harness (vpflip/support/latency.hpp): percentiles of the regulation step
# in a closed-loop flip and the heap allocations inside the step calls, counted by the replaced
# allocator it shares with the tests (support/, vpflip_heap_counter).
add_executable(vpflip_latency_tool latency.cpp)
set_target_properties(vpflip_latency_tool PROPERTIES OUTPUT_NAME vpflip_latency)
target_link_libraries(vpflip_latency_tool PRIVATE vpflip::latency vpflip_heap_counter)

# Smoke tests: every benchmark runs a few iterations (make bench-smoke), so none rots.
# No timing is asserted (timings belong in bench/, never in a test).
if(VPFLIP_BUILD_TESTS)
  add_test(NAME BenchSmoke COMMAND vpflip_bench --benchmark_min_time=0.001)
  add_test(NAME LatencySmoke COMMAND vpflip_latency_tool --steps 2000 --require-zero-allocations)
endif()
