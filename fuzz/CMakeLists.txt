# libFuzzer harnesses of the core (docs/reliability.md, "Sanitizers and fuzzing"), a project of
# its own so that the normal build never needs clang: `make fuzz` configures it with clang and
# runs every harness for a fixed budget.
#   cmake -S fuzz -B build/fuzz -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++
cmake_minimum_required(VERSION 3.18)
project(vpflip_fuzz LANGUAGES C CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "libFuzzer needs clang (-DCMAKE_CXX_COMPILER=clang++)")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# The library is instrumented for coverage and checked by ASan + UBSan (any report aborts, which
# libFuzzer records as a crash); only the harnesses link libFuzzer's main().
set(VPFLIP_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
add_compile_options(${VPFLIP_FUZZ_SANITIZERS} -fsanitize=fuzzer-no-link)
add_link_options(${VPFLIP_FUZZ_SANITIZERS})

# The core's own targets, of which only vpflip::control (Eigen only) is built.
set(VPFLIP_PCH OFF CACHE BOOL "" FORCE)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/.. vpflip EXCLUDE_FROM_ALL)

foreach(harness fuzz_allocator fuzz_care fuzz_control_step)
  add_executable(${harness} ${harness}.cpp)
  target_link_libraries(${harness} PRIVATE vpflip::control)
  target_link_options(${harness} PRIVATE -fsanitize=fuzzer)
endforeach()
