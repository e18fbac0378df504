rotorkit_add_plugin(mbc SOURCES mbc.cpp TESTS test_mbc.cpp LIBRARIES rotorkit::numerics)
# The test runs the floquet analysis on the same mock system (MBC + eigen against Floquet).
if(TARGET test_mbc AND TARGET floquet)
  add_dependencies(test_mbc floquet)
endif()
# floquet's ground-resonance test runs mbc on the example too (floquet's folder comes first).
if(TARGET test_floquet)
  add_dependencies(test_floquet mbc)
endif()
