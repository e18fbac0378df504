# Kernel, CLI, loader and validation tests. Plugin-specific tests live beside each plugin.

# Test-local plugins for the loader's failure paths. They are built outside lib/rotorkit/ so the
# default plugin search never sees them.
set(bad_plugin_dir ${CMAKE_CURRENT_BINARY_DIR}/plugins)
foreach(p no_descriptor bad_abi duplicate_spring throwing_factory static_init_throws)
  add_library(test_plugin_${p} MODULE plugins/${p}.cpp)
  target_link_libraries(test_plugin_${p} PRIVATE rotorkit::kernel)
  set_target_properties(test_plugin_${p} PROPERTIES PREFIX "lib" OUTPUT_NAME ${p} LIBRARY_OUTPUT_DIRECTORY ${bad_plugin_dir})
endforeach()

rotorkit_add_test_executable(test_kernel test_params.cpp test_constraints.cpp test_validation_structures.cpp test_cli.cpp test_rotor.cpp test_plot.cpp
                             test_output.cpp test_conformance.cpp test_hygiene.cpp)
target_compile_definitions(test_kernel PRIVATE ROTORKIT_CLI="$<TARGET_FILE:rotorkit_cli>" ROTORKIT_BAD_PLUGIN_DIR="${bad_plugin_dir}"
                                               ROTORKIT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(test_kernel rotorkit_cli test_plugin_no_descriptor test_plugin_bad_abi test_plugin_duplicate_spring test_plugin_throwing_factory
                 test_plugin_static_init_throws)
get_property(_all_plugins GLOBAL PROPERTY ROTORKIT_PLUGINS)
add_dependencies(test_kernel ${_all_plugins})
add_test(NAME kernel.tests COMMAND test_kernel)

# The plugin template, built out of tree against an installed Rotorkit.
add_test(NAME sdk.template_out_of_tree
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/template_test.sh ${CMAKE_COMMAND} ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR} ${CMAKE_BUILD_TYPE})
set_tests_properties(sdk.template_out_of_tree PROPERTIES TIMEOUT 600)
if(ROTORKIT_SANITIZE)
  # The template links the instrumented kernel, so it must be instrumented too.
  set_tests_properties(sdk.template_out_of_tree PROPERTIES ENVIRONMENT "CXXFLAGS=-fsanitize=address,undefined -fno-omit-frame-pointer")
endif()

# Regression tests of the section-driver cases in examples/airfoil (and the OpenFAST UA2 comparison).
rotorkit_add_test_executable(test_airfoil_examples test_airfoil_examples.cpp)
# The UA2 comparison plots are written to <build>/tests/plots.
target_compile_definitions(test_airfoil_examples PRIVATE ROTORKIT_CLI="$<TARGET_FILE:rotorkit_cli>" ROTORKIT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                         ROTORKIT_PLOT_DIR="${CMAKE_CURRENT_BINARY_DIR}/plots")
add_dependencies(test_airfoil_examples rotorkit_cli)
foreach(p simple_airloads table_airloads linear_unsteady leishman_beddoes)
  if(TARGET ${p})
    add_dependencies(test_airfoil_examples ${p})
  endif()
endforeach()
add_test(NAME airfoil.examples COMMAND test_airfoil_examples)

# Rotor examples (rotating_beam, articulated_rotor) against stored references, and the
# articulated-blade validation with nonlinear_beam on hinges.
rotorkit_add_test_executable(test_rotor_examples test_rotor_examples.cpp)
target_compile_definitions(test_rotor_examples PRIVATE ROTORKIT_CLI="$<TARGET_FILE:rotorkit_cli>" ROTORKIT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(test_rotor_examples rotorkit_cli ${_all_plugins})
add_test(NAME rotor.examples COMMAND test_rotor_examples)

# Classical rigid-blade flapping theory (header-only references in flap_theory.hpp, for validating the rotor model).
rotorkit_add_test_executable(test_flap_theory test_flap_theory.cpp)
add_test(NAME flap_theory.tests COMMAND test_flap_theory)

# Aeroelastic coupling: airloads and inflow in the structural residual, against rotor theory.
rotorkit_add_test_executable(test_aeroelastic test_aeroelastic.cpp)
target_compile_definitions(test_aeroelastic PRIVATE ROTORKIT_CLI="$<TARGET_FILE:rotorkit_cli>" ROTORKIT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(test_aeroelastic rotorkit_cli ${_all_plugins})
# Three groups, so that ctest -j spreads the suite's longest executable over the cores.
add_test(NAME aeroelastic.tests COMMAND test_aeroelastic "~[trim]~[examples]")
add_test(NAME aeroelastic.trim COMMAND test_aeroelastic "[trim]")
add_test(NAME aeroelastic.examples COMMAND test_aeroelastic "[examples]")

# The loads engineers read (acp_loads, rotor_loads, rotor_harmonics, blade_loads) and the disk-map plot.
rotorkit_add_test_executable(test_aero_output test_aero_output.cpp)
target_link_libraries(test_aero_output PRIVATE rotorkit::numerics)
add_dependencies(test_aero_output ${_all_plugins})
add_test(NAME aero_output.tests COMMAND test_aero_output)

# The run database: concurrent writers, runs list/show/diff, restart bit for bit, a killed run, bad databases.
rotorkit_add_test_executable(test_run_db test_run_db.cpp)
find_package(SQLite3 REQUIRED)
target_link_libraries(test_run_db PRIVATE SQLite::SQLite3)
target_compile_definitions(test_run_db PRIVATE ROTORKIT_CLI="$<TARGET_FILE:rotorkit_cli>")
add_dependencies(test_run_db rotorkit_cli ${_all_plugins})
add_test(NAME run_db.tests COMMAND test_run_db)

# No test records into the user's run database (rotorkit run records every run): each test of
# this folder gets its own database under the build tree, set once the folder's tests are all
# declared (deferred to the end of this file, wherever tests are added).
function(rotorkit_tests_own_run_databases)
  get_property(_tests DIRECTORY PROPERTY TESTS)
  foreach(t ${_tests})
    set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT "ROTORKIT_DB=${CMAKE_CURRENT_BINARY_DIR}/run_databases/${t}.sqlite")
  endforeach()
endfunction()
cmake_language(DEFER CALL rotorkit_tests_own_run_databases)

# Results for other programs: HDF5 (read back with the HDF5 C API) and ParaView files (parsed back).
rotorkit_add_test_executable(test_results_files test_results_files.cpp)
target_link_libraries(test_results_files PRIVATE rotorkit::numerics PkgConfig::HDF5)
target_compile_definitions(test_results_files PRIVATE ROTORKIT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(test_results_files ${_all_plugins})
add_test(NAME results_files.tests COMMAND test_results_files)
# The same files opened by the Python readers users have (Debian's interpreter and packages, which
# ./rk installs: python3-h5py, python3-numpy, python3-meshio): bit-identical matrices through h5py,
# point and cell counts through meshio.
execute_process(COMMAND /usr/bin/python3 -c "import h5py, numpy" RESULT_VARIABLE _rotorkit_no_h5py OUTPUT_QUIET ERROR_QUIET)
if(_rotorkit_no_h5py EQUAL 0)
  add_test(NAME results_files.h5py COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_h5py.py $<TARGET_FILE:rotorkit_cli>)
else()
  message(STATUS "/usr/bin/python3 has no h5py and numpy (Debian python3-h5py python3-numpy): results_files.h5py left out")
endif()
execute_process(COMMAND /usr/bin/python3 -c "import meshio" RESULT_VARIABLE _rotorkit_no_meshio OUTPUT_QUIET ERROR_QUIET)
if(_rotorkit_no_meshio EQUAL 0)
  add_test(NAME results_files.meshio COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_meshio.py $<TARGET_FILE:rotorkit_cli>)
else()
  message(STATUS "/usr/bin/python3 has no meshio (Debian python3-meshio): results_files.meshio left out")
endif()

# Free-flight trim of a helicopter with its rotors (examples/simple_helicopter) against the
# textbook trim equations.
rotorkit_add_test_executable(test_free_flight test_free_flight.cpp)
target_compile_definitions(test_free_flight PRIVATE ROTORKIT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(test_free_flight ${_all_plugins})
add_test(NAME free_flight.trim COMMAND test_free_flight)
