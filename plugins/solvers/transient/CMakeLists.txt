rotorkit_add_plugin(transient SOURCES transient.cpp integrator.cpp trim.cpp initial_trim.cpp TESTS test_transient.cpp test_initial_trim.cpp
                    LIBRARIES rotorkit::numerics)
