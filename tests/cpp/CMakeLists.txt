find_package(GTest REQUIRED)
include(GoogleTest)
# One test file per source file, in folders that mirror cpp/src (the tests of support/src, the
# instrumentation, in instrumentation/); shared fixtures, headers only, in support/.
file(GLOB_RECURSE VPFLIP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(vpflip_tests ${VPFLIP_TEST_SOURCES})
# The project root too: the host tests of the image's flight include "embedded/flip_loop.hpp".
target_include_directories(vpflip_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/support
                           ${PROJECT_SOURCE_DIR})
target_link_libraries(vpflip_tests PRIVATE vpflip::core vpflip::latency vpflip_heap_counter
                      GTest::gtest GTest::gtest_main)
# The tests compile at -O1 (the library under test keeps its Release flags): the suite runs in
# seconds either way, and -O3 doubled its build time.
target_compile_options(vpflip_tests PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-O1>)
if(VPFLIP_PCH)
  target_precompile_headers(vpflip_tests PRIVATE <gtest/gtest.h> <Eigen/Dense> <cmath> <string> <vector>)
endif()
gtest_discover_tests(vpflip_tests DISCOVERY_TIMEOUT 60)
