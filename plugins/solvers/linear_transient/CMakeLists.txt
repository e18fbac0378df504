rotorkit_add_plugin(linear_transient SOURCES linear_transient.cpp TESTS test_linear_transient.cpp LIBRARIES rotorkit::numerics)
