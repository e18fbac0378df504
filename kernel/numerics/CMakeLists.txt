# rotorkit::numerics: the shared numerics of analysis plugins (state-space form, condensation of
# algebraic DOFs, modes tables, the linearised system along a base solution, harmonics, momentum
# theory, Biot-Savart, the airloads and internal-loads tables). Not part of the plugin contract
# (sdk/): a plugin that uses it says so, rotorkit_add_plugin(NAME ... LIBRARIES rotorkit::numerics),
# and its compiled parts are built once here instead of in every plugin that includes them.
add_library(rotorkit_numerics SHARED src/modes.cpp)
add_library(rotorkit::numerics ALIAS rotorkit_numerics)
set_target_properties(rotorkit_numerics PROPERTIES EXPORT_NAME numerics)
target_include_directories(rotorkit_numerics PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(rotorkit_numerics PUBLIC rotorkit::kernel)
