rotorkit_add_plugin(peters_he SOURCES peters_he.cpp TESTS test_peters_he.cpp LIBRARIES rotorkit::numerics)
