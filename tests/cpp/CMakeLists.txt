find_package(GTest REQUIRED)
include(GoogleTest)
# Tests mirror the sources (riccati/, linalg/, ...); shared fixtures are headers in support/.
file(GLOB_RECURSE VPFLIP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# heap_counter.cpp: the counting allocator of heap_counter.hpp (shared with bench/vpflip_latency).
add_executable(vpflip_tests ${VPFLIP_TEST_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/heap_counter.cpp)
target_include_directories(vpflip_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                               ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(vpflip_tests PRIVATE vpflip::core GTest::gtest GTest::gtest_main)
gtest_discover_tests(vpflip_tests DISCOVERY_TIMEOUT 60)
