cmake_minimum_required(VERSION 3.20)
project(rotorkit VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -O2 for release builds (the project's measured configuration), asserts off.
set(ROTORKIT_OPT_LEVEL "-O2" CACHE STRING "Optimisation flag of release builds (CI's sanitizer pass uses -O1)")
set(CMAKE_CXX_FLAGS_RELEASE "${ROTORKIT_OPT_LEVEL} -DNDEBUG")

option(ROTORKIT_WERROR "Treat warnings as errors" OFF)
option(ROTORKIT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ROTORKIT_BUILD_TESTS "Build the tests" ON)
option(ROTORKIT_BUILD_BENCH "Build the benchmarks (needs Google Benchmark)" ON)
set(ROTORKIT_SKIP_PLUGINS "" CACHE STRING "Plugin folders (kind/name, e.g. aero/table_airloads) left out of the build")

# -Wmaybe-uninitialized: GCC 12 false positives on std::variant copies.
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-maybe-uninitialized)
if(ROTORKIT_WERROR)
  add_compile_options(-Werror)
endif()
if(ROTORKIT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(ROTORKIT_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/lib/rotorkit)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../lib")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(Boost 1.70 REQUIRED)
# HDF5 results (kernel/src/hdf5.cpp; linked privately by the kernel, and by tests that read files back).
# (pkg-config: Debian's hdf5.pc; CMake's FindHDF5 would need the C language enabled.)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)

include(sdk/cmake/RotorkitPlugin.cmake)
if(ROTORKIT_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  enable_testing()
endif()

add_subdirectory(kernel)
add_subdirectory(apps)

# Every plugin folder is picked up on its own: adding a model never edits a central list.
foreach(kind elements aero inflow solvers)
  file(GLOB plugin_dirs LIST_DIRECTORIES true ${CMAKE_SOURCE_DIR}/plugins/${kind}/*)
  list(SORT plugin_dirs)
  foreach(dir ${plugin_dirs})
    file(RELATIVE_PATH rel ${CMAKE_SOURCE_DIR}/plugins ${dir})
    if(EXISTS ${dir}/CMakeLists.txt AND NOT rel IN_LIST ROTORKIT_SKIP_PLUGINS)
      add_subdirectory(${dir})
    endif()
  endforeach()
endforeach()

option(ROTORKIT_BUILD_PYTHON "Build the Python package (python/; needs pybind11-dev)" ON)
if(ROTORKIT_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(ROTORKIT_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(ROTORKIT_BUILD_BENCH AND EXISTS ${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt)
  find_package(benchmark QUIET)
  add_subdirectory(bench)
endif()

# `runtime`: what running a model needs (the CLI and every plugin), without tests and benchmarks
# (./rk demo builds only this).
get_property(_runtime_plugins GLOBAL PROPERTY ROTORKIT_PLUGINS)
add_custom_target(runtime)
add_dependencies(runtime rotorkit_cli ${_runtime_plugins})

include(sdk/cmake/Install.cmake)
