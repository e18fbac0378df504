rotorkit_add_plugin(joint SOURCES joint.cpp TESTS test_joint.cpp)
