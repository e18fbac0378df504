rotorkit_add_plugin(static SOURCES static.cpp TESTS test_static.cpp LIBRARIES rotorkit::numerics)
