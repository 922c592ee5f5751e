# The flight library (vpflip::flight: cmake/flight_sources.cmake's sources compiled with
# -fno-exceptions -fno-rtti on the host, as the Cortex-M7 build compiles them) and a test program
# built the same way (no GoogleTest: it needs exceptions) of what only that build can do: report a
# refused configuration as a status value.
add_executable(vpflip_noexcept_test test_noexcept.cpp)
target_link_libraries(vpflip_noexcept_test PRIVATE vpflip::flight)
target_compile_options(vpflip_noexcept_test PRIVATE -fno-exceptions -fno-rtti
                       $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
add_test(NAME NoExceptions.FlightSourcesReportErrorsAsStatusValues COMMAND vpflip_noexcept_test)
