# vpflip: C++17 core (Eigen, SUNDIALS/CVODES) + optional pybind11 module.
# The core target vpflip::core builds and installs with no Python anywhere.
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
if(SKBUILD)
  set(VPFLIP_BUILD_PYTHON ON)
endif()

include(GNUInstallDirs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvodes)

file(GLOB_RECURSE VPFLIP_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/*.cpp)
add_library(vpflip_core STATIC ${VPFLIP_CORE_SOURCES})
add_library(vpflip::core ALIAS vpflip_core)
set_target_properties(vpflip_core PROPERTIES
  EXPORT_NAME core
  OUTPUT_NAME vpflip_core
  POSITION_INDEPENDENT_CODE ON)
target_include_directories(vpflip_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Private headers of the sources (linalg/dense_lu.hpp, riccati/care_internal.hpp, ...).
target_include_directories(vpflip_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)
target_compile_features(vpflip_core PUBLIC cxx_std_17)
target_link_libraries(vpflip_core PUBLIC Eigen3::Eigen SUNDIALS::cvodes)
target_compile_options(vpflip_core PRIVATE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)

if(NOT SKBUILD)
  include(CMakePackageConfigHelpers)
  install(TARGETS vpflip_core EXPORT vpflipTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(DIRECTORY cpp/include/vpflip DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT vpflipTargets NAMESPACE vpflip::
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vpflip)
  configure_package_config_file(cmake/vpflipConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/vpflipConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vpflip)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/vpflipConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/vpflipConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/vpflipConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vpflip)
endif()

if(VPFLIP_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  # Debian's pybind11 2.10 breaks with NumPy 2: require PyPI's >= 3.
  find_package(pybind11 3.0 CONFIG REQUIRED)
  file(GLOB VPFLIP_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/bindings/*.cpp)
  pybind11_add_module(_core ${VPFLIP_BINDING_SOURCES})
  target_link_libraries(_core PRIVATE vpflip::core)
  if(SKBUILD)
    install(TARGETS _core DESTINATION vpflip)
    # The readings table ships with the package: the reproduction report quotes its "why".
    install(FILES docs/readings.md DESTINATION vpflip)
  endif()
endif()

if(VPFLIP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()

if(VPFLIP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
