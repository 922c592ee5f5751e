find_package(GTest REQUIRED)
include(GoogleTest)
# One test file per source file, in folders that mirror cpp/src (the tests of support/src, the
# instrumentation, in instrumentation/); shared fixtures, headers only, in support/.
file(GLOB_RECURSE VPFLIP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(vpflip_tests ${VPFLIP_TEST_SOURCES})
target_include_directories(vpflip_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(vpflip_tests PRIVATE vpflip::core vpflip::latency vpflip_heap_counter
                      GTest::gtest GTest::gtest_main)
gtest_discover_tests(vpflip_tests DISCOVERY_TIMEOUT 60)
