# Install the kernel, the sdk headers, the CLI, the built-in plugins and the CMake package,
# so that find_package(rotorkit) + rotorkit_add_plugin(...) builds an out-of-tree plugin.
include(CMakePackageConfigHelpers)
install(TARGETS rotorkit rotorkit_numerics rotorkit_cli EXPORT rotorkitTargets
        LIBRARY DESTINATION lib RUNTIME DESTINATION bin)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/sdk/include/ ${CMAKE_SOURCE_DIR}/kernel/include/ ${CMAKE_SOURCE_DIR}/kernel/numerics/include/
        DESTINATION include)
get_property(_plugins GLOBAL PROPERTY ROTORKIT_PLUGINS)
install(TARGETS ${_plugins} LIBRARY DESTINATION lib/rotorkit)
install(EXPORT rotorkitTargets NAMESPACE rotorkit:: DESTINATION lib/cmake/rotorkit)
configure_package_config_file(${CMAKE_SOURCE_DIR}/sdk/cmake/rotorkitConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/rotorkitConfig.cmake INSTALL_DESTINATION lib/cmake/rotorkit)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/rotorkitConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/rotorkitConfig.cmake ${CMAKE_BINARY_DIR}/rotorkitConfigVersion.cmake
              ${CMAKE_SOURCE_DIR}/sdk/cmake/RotorkitPlugin.cmake ${CMAKE_SOURCE_DIR}/sdk/cmake/catch_main.cpp
        DESTINATION lib/cmake/rotorkit)
