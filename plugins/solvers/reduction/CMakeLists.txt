rotorkit_add_plugin(reduction SOURCES reduction.cpp TESTS test_reduction.cpp LIBRARIES rotorkit::numerics)
