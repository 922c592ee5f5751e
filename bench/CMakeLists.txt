# Google Benchmark suite (Debian's libbenchmark-dev). Every bench/*.cpp is one part of
# vpflip_bench; run it with `make bench` or build/<dir>/bench/vpflip_bench.
find_package(benchmark REQUIRED)
file(GLOB VPFLIP_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(vpflip_bench ${VPFLIP_BENCH_SOURCES})
target_link_libraries(vpflip_bench PRIVATE vpflip::core benchmark::benchmark_main)

# Smoke test: every benchmark runs a few iterations in the test command, so none rots.
# No timing is asserted (timings belong in bench/, never in a test).
if(VPFLIP_BUILD_TESTS)
  add_test(NAME BenchSmoke COMMAND vpflip_bench --benchmark_min_time=0.001)
endif()
