# Coupled rotor throughput: the forward-flight example (4 blades x 10 ACPs) marched for ten
# revolutions; prints revolutions per second and the ratio to real time.
add_executable(bench_forward_flight bench_forward_flight.cpp)
target_link_libraries(bench_forward_flight PRIVATE rotorkit::kernel)
target_compile_definitions(bench_forward_flight PRIVATE ROTORKIT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# Trim cost in revolutions: examples/wind_tunnel_trim's trim time over one revolution's.
add_executable(bench_trim bench_trim.cpp)
target_link_libraries(bench_trim PRIVATE rotorkit::kernel)
target_compile_definitions(bench_trim PRIVATE ROTORKIT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
