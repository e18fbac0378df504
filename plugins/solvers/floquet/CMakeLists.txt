rotorkit_add_plugin(floquet SOURCES floquet.cpp TESTS test_floquet.cpp test_ground_resonance.cpp test_moving_base.cpp LIBRARIES rotorkit::numerics)
