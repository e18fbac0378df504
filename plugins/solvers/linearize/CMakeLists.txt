rotorkit_add_plugin(linearize SOURCES linearize.cpp TESTS test_linearize.cpp LIBRARIES rotorkit::numerics)
