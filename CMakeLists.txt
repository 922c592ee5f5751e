# vpflip: C++17 core (Eigen, SUNDIALS/CVODES) + optional pybind11 module.
# Two libraries (docs/architecture.md):
#   vpflip::control  Eigen only: parameters, SO(3), models, allocation, the per-step CARE, the
#                    gain schedule and the controllers (what a flight computer runs);
#   vpflip::core     adds CVODES (the backward Riccati sweep), the plants and the simulator.
# Benchmark and test helpers are targets of their own (support/). Neither library needs Python.
cmake_minimum_required(VERSION 3.18)
project(vpflip VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VPFLIP_BUILD_PYTHON "Build the pybind11 module vpflip._core" OFF)
option(VPFLIP_BUILD_TESTS "Build the GoogleTest suite" OFF)
option(VPFLIP_BUILD_BENCH "Build the Google Benchmark suite" OFF)
# Eigen's headers and templates dominate the compile time: precompile the headers once per
# target, and compile the sources in batches (unity build: each Eigen instantiation once per
# batch). Together they take a clean build from 16 to 6 CPU minutes here.
option(VPFLIP_PCH "Precompile the heaviest headers (Eigen, GoogleTest, pybind11)" ON)
option(VPFLIP_UNITY_BUILD "Compile the sources in batches of 8 (CMake's unity build)" ON)
if(VPFLIP_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()
if(SKBUILD)
  set(VPFLIP_BUILD_PYTHON ON)
endif()

include(GNUInstallDirs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvodes)

# Sources by library: everything under cpp/src is vpflip::control except what needs CVODES or
# belongs to simulation (the DRE sweep and its SUNDIALS kernels, plants, the simulator).
file(GLOB_RECURSE VPFLIP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/*.cpp)
set(VPFLIP_CORE_ONLY "/cpp/src/(riccati/(dre_(problem|rhs|cvodes|rk4|sweep)|sundials_fast_ops)\\.cpp|plant/.*|sim/.*|control/sddre_sweep\\.cpp)$")
set(VPFLIP_CONTROL_SOURCES ${VPFLIP_SOURCES})
list(FILTER VPFLIP_CONTROL_SOURCES EXCLUDE REGEX "${VPFLIP_CORE_ONLY}")
set(VPFLIP_CORE_SOURCES ${VPFLIP_SOURCES})
list(FILTER VPFLIP_CORE_SOURCES INCLUDE REGEX "${VPFLIP_CORE_ONLY}")

function(vpflip_library target alias)
  add_library(${target} STATIC ${ARGN})
  add_library(vpflip::${alias} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${alias} OUTPUT_NAME ${target}
                        POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${target}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
endfunction()

vpflip_library(vpflip_control control ${VPFLIP_CONTROL_SOURCES})
target_link_libraries(vpflip_control PUBLIC Eigen3::Eigen)
vpflip_library(vpflip_core core ${VPFLIP_CORE_SOURCES})
target_link_libraries(vpflip_core PUBLIC vpflip_control SUNDIALS::cvodes)
# The flight library (vpflip::flight): the sources of vpflip::control that build without
# exceptions or RTTI (cmake/flight_sources.cmake), built so, Eigen only. What a flight computer
# links (docs/embedded.md); tests/noexcept runs against it. Its own objects: not batched (unity)
# with the host's, whose exception-enabled code it must not share.
include(cmake/flight_sources.cmake)
list(TRANSFORM VPFLIP_FLIGHT_NOEXCEPT_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/
     OUTPUT_VARIABLE VPFLIP_FLIGHT_LIBRARY_SOURCES)
vpflip_library(vpflip_flight flight ${VPFLIP_FLIGHT_LIBRARY_SOURCES})
target_link_libraries(vpflip_flight PUBLIC Eigen3::Eigen)
target_compile_options(vpflip_flight PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-exceptions -fno-rtti>)
set_target_properties(vpflip_flight PROPERTIES UNITY_BUILD OFF)
if(VPFLIP_PCH)
  target_precompile_headers(vpflip_control PRIVATE <Eigen/Dense> <algorithm> <cmath> <sstream> <string>)
  target_precompile_headers(vpflip_core REUSE_FROM vpflip_control)
endif()

# Test and benchmark helpers: the counting allocator and the latency harness (support/).
add_subdirectory(support)

# The C++ package (install component "cpp"): the three libraries, the headers and the CMake config for
# find_package(vpflip). Declared in every build, the wheel's too, so that `make test` compiles once
# and installs the C++ package from the same tree (the wheel installs only component "python").
include(CMakePackageConfigHelpers)
install(TARGETS vpflip_flight vpflip_control vpflip_core EXPORT vpflipTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT cpp
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT cpp
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY cpp/include/vpflip DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT cpp)
install(EXPORT vpflipTargets NAMESPACE vpflip::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vpflip COMPONENT cpp)
configure_package_config_file(cmake/vpflipConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/vpflipConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vpflip)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/vpflipConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/vpflipConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/vpflipConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vpflip COMPONENT cpp)

if(VPFLIP_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  # Debian's pybind11 2.10 breaks with NumPy 2: require PyPI's >= 3.
  find_package(pybind11 3.0 CONFIG REQUIRED)
  # No link-time optimization of the module: the bindings are thin (the numerics are in the
  # static core, compiled without it), and LTO made linking the slowest step of the build.
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
  file(GLOB VPFLIP_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/bindings/*.cpp)
  pybind11_add_module(_core ${VPFLIP_BINDING_SOURCES})
  target_link_libraries(_core PRIVATE vpflip::core vpflip::latency)
  # The bindings are argument conversion, never in a hot loop (a whole run is one call): -O1
  # compiles them in about half the time of -O3 with no difference a call could measure.
  target_compile_options(_core PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-O1>)
  if(VPFLIP_PCH)
    target_precompile_headers(_core PRIVATE <pybind11/pybind11.h> <pybind11/eigen.h> <pybind11/numpy.h>
                              <pybind11/stl.h> <Eigen/Dense>)
  endif()
  if(SKBUILD)
    install(TARGETS _core DESTINATION vpflip COMPONENT python)
    # The readings table ships with the package: the reproduction report quotes its "why".
    install(FILES docs/readings.md DESTINATION vpflip COMPONENT python)
  endif()
endif()

if(VPFLIP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
  add_subdirectory(tests/noexcept)
endif()

if(VPFLIP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
