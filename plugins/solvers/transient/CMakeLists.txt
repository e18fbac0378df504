rotorkit_add_plugin(transient SOURCES transient.cpp integrator.cpp trim.cpp TESTS test_transient.cpp)
