# Biot–Savart throughput (segment–point interactions per second, 1 core and all cores, with and
# without the Vatistas core) and free-wake relaxation time for the hover case (bench_free_wake).
add_executable(bench_biot_savart bench_biot_savart.cpp)
target_link_libraries(bench_biot_savart PRIVATE rotorkit::kernel rotorkit::numerics)
include(${CMAKE_SOURCE_DIR}/plugins/inflow/common/vector_flags.cmake)
rotorkit_inflow_vector_flags(bench_biot_savart)
add_executable(bench_free_wake bench_free_wake.cpp)
target_link_libraries(bench_free_wake PRIVATE rotorkit::kernel rotorkit::numerics)
rotorkit_inflow_vector_flags(bench_free_wake)
