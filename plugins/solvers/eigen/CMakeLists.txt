rotorkit_add_plugin(eigen SOURCES eigen.cpp sparse_modes.cpp TESTS test_eigen.cpp LIBRARIES rotorkit::numerics)
