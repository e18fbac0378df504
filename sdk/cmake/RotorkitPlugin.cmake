# rotorkit_add_plugin(NAME SOURCES a.cpp ... [TESTS test_a.cpp ...] [LIBRARIES lib ...])
#
# Builds one plugin library (lib<NAME>.so, loadable, never linked against), its Catch2 tests,
# and a `rotorkit conform` test of it. The same function serves in-tree plugins and out-of-tree
# ones built against an installed Rotorkit (find_package(rotorkit)).
get_filename_component(_rotorkit_sdk_cmake_dir "${CMAKE_CURRENT_LIST_FILE}" DIRECTORY)
set(ROTORKIT_CATCH_MAIN_SOURCE "${_rotorkit_sdk_cmake_dir}/catch_main.cpp" CACHE INTERNAL "")

# A plugin project built against an installed Rotorkit builds its tests (Catch2 and `rotorkit
# conform`) unless told not to; in tree, the top-level option of the same name decides.
option(ROTORKIT_BUILD_TESTS "Build the plugins' tests" ON)
option(ROTORKIT_NO_TEST_PCH "Compile the tests without the shared precompiled Catch2 header" OFF)

# The object with the one Catch2 main of all tests, and the precompiled Catch2 header every test
# reuses: parsing catch.hpp costs ~0.8 s of CPU per test file (GCC 12, -O2), loading it
# precompiled ~0.17 s; over the ~50 test files of a build that is ~30 s of CPU. It is
# built by an object library of one empty file with the tests' usage requirements and flags
# (rotorkit::kernel, Catch2), so it is valid for them; ROTORKIT_NO_TEST_PCH=ON leaves it out.
# (Only Catch2: headers whose inline functions instantiate templates, such as Eigen code, cost the
# same with a precompiled header, since instantiation is done again in every file.)
function(rotorkit_add_catch_main)
  if(TARGET rotorkit_catch_main)
    return()
  endif()
  add_library(rotorkit_catch_main OBJECT ${ROTORKIT_CATCH_MAIN_SOURCE})
  target_link_libraries(rotorkit_catch_main PUBLIC Catch2::Catch2)
  if(NOT ROTORKIT_NO_TEST_PCH)
    set(pch_source ${CMAKE_BINARY_DIR}/rotorkit_test_pch.cpp)
    if(NOT EXISTS ${pch_source})
      file(WRITE ${pch_source} "// The precompiled header of the tests is built with this file.\n")
    endif()
    add_library(rotorkit_test_pch OBJECT ${pch_source})
    target_link_libraries(rotorkit_test_pch PRIVATE rotorkit::kernel Catch2::Catch2)
    target_precompile_headers(rotorkit_test_pch PRIVATE <catch2/catch.hpp>)
  endif()
endfunction()

# A test executable of the sources given: the Catch2 main, linked to the kernel and Catch2,
# compiled with the shared precompiled header.
function(rotorkit_add_test_executable target)
  rotorkit_add_catch_main()
  add_executable(${target} ${ARGN} $<TARGET_OBJECTS:rotorkit_catch_main>)
  target_link_libraries(${target} PRIVATE rotorkit::kernel Catch2::Catch2)
  if(NOT ROTORKIT_NO_TEST_PCH)
    target_precompile_headers(${target} REUSE_FROM rotorkit_test_pch)
  endif()
endfunction()

function(rotorkit_add_plugin name)
  cmake_parse_arguments(P "" "" "SOURCES;TESTS;LIBRARIES" ${ARGN})
  if(NOT P_SOURCES)
    message(FATAL_ERROR "rotorkit_add_plugin(${name}): give SOURCES")
  endif()
  # While several people edit one tree, a plugin whose files are not written yet can be skipped
  # (-DROTORKIT_SKIP_INCOMPLETE_PLUGINS=ON, a developer setting; CI keeps it OFF so a missing file fails).
  if(ROTORKIT_SKIP_INCOMPLETE_PLUGINS)
    foreach(f ${P_SOURCES} ${P_TESTS})
      if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${f})
        message(WARNING "rotorkit_add_plugin(${name}): ${f} does not exist yet; plugin skipped")
        return()
      endif()
    endforeach()
  endif()
  add_library(${name} MODULE ${P_SOURCES})
  # LIBRARIES: what the plugin links besides the kernel, e.g. rotorkit::numerics (its tests too).
  target_link_libraries(${name} PRIVATE rotorkit::kernel ${P_LIBRARIES})
  set_target_properties(${name} PROPERTIES PREFIX "lib" CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                                           INSTALL_RPATH "$ORIGIN/..")
  if(DEFINED ROTORKIT_PLUGIN_OUTPUT_DIR)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ROTORKIT_PLUGIN_OUTPUT_DIR})
  endif()
  set_property(GLOBAL APPEND PROPERTY ROTORKIT_PLUGINS ${name})
  if(NOT TARGET rotorkit::cli)
    return()
  endif()
  if(BUILD_TESTING OR ROTORKIT_BUILD_TESTS)
    if(P_TESTS)
      rotorkit_add_test_executable(test_${name} ${P_TESTS})
      target_link_libraries(test_${name} PRIVATE ${P_LIBRARIES})
      target_compile_definitions(test_${name} PRIVATE ROTORKIT_PLUGIN_FILE="$<TARGET_FILE:${name}>"
                                                      ROTORKIT_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
      add_dependencies(test_${name} ${name})
      add_test(NAME ${name}.tests COMMAND test_${name})
    endif()
    add_test(NAME ${name}.conform COMMAND $<TARGET_FILE:rotorkit::cli> conform $<TARGET_FILE:${name}>)
  endif()
endfunction()
