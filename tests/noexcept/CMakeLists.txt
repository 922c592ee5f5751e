# The flight library's exception-free sources (cmake/flight_sources.cmake) compiled with
# -fno-exceptions -fno-rtti on the host, as the Cortex-M7 build compiles them, and a test
# program (no GoogleTest: it needs exceptions) of what only that build can do: report a refused
# configuration as a status value.
include(${PROJECT_SOURCE_DIR}/cmake/flight_sources.cmake)
list(TRANSFORM VPFLIP_FLIGHT_NOEXCEPT_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/cpp/src/)
add_executable(vpflip_noexcept_test test_noexcept.cpp ${VPFLIP_FLIGHT_NOEXCEPT_SOURCES})
# Its own objects of the library sources: not batched with the host's (unity) or its PCH.
set_target_properties(vpflip_noexcept_test PROPERTIES UNITY_BUILD OFF)
target_include_directories(vpflip_noexcept_test PRIVATE ${PROJECT_SOURCE_DIR}/cpp/include
                           ${PROJECT_SOURCE_DIR}/cpp/src)
target_link_libraries(vpflip_noexcept_test PRIVATE Eigen3::Eigen)
target_compile_options(vpflip_noexcept_test PRIVATE -fno-exceptions -fno-rtti
                       $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
add_test(NAME NoExceptions.FlightSourcesReportErrorsAsStatusValues COMMAND vpflip_noexcept_test)
