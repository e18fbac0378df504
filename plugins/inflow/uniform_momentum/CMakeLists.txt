rotorkit_add_plugin(uniform_momentum SOURCES uniform_momentum.cpp TESTS test_uniform_momentum.cpp LIBRARIES rotorkit::numerics)
