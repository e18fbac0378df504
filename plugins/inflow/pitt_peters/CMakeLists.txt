rotorkit_add_plugin(pitt_peters SOURCES pitt_peters.cpp TESTS test_pitt_peters.cpp LIBRARIES rotorkit::numerics)
