# Damped eigenanalysis of the articulated rotor (examples/articulated_rotor) with its blades
# refined from 300 to 20,000 DOFs: 24 modes by the sparse shift-invert path beside the dense QZ
# (where it runs in reasonable time), their agreement and the growth exponents.
add_executable(bench_eigen bench_eigen.cpp)
target_link_libraries(bench_eigen PRIVATE rotorkit::kernel)
target_compile_options(bench_eigen PRIVATE -O2)
target_compile_definitions(bench_eigen PRIVATE ROTORKIT_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
