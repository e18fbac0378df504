file(GLOB_RECURSE kernel_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(rotorkit SHARED ${kernel_sources})
add_library(rotorkit::kernel ALIAS rotorkit)
set_target_properties(rotorkit PROPERTIES EXPORT_NAME kernel)
target_include_directories(rotorkit PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/sdk/include>
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/kernel/include>
  $<INSTALL_INTERFACE:include>)
target_include_directories(rotorkit PRIVATE /usr/include/suitesparse)
# std::filesystem paths in Boost.DLL (no boost_filesystem in our ABI).
target_compile_definitions(rotorkit PUBLIC BOOST_DLL_USE_STD_FS)
# The run database (run_db.cpp).
find_package(SQLite3 REQUIRED)
target_link_libraries(rotorkit
  PUBLIC Eigen3::Eigen spdlog::spdlog fmt::fmt Boost::headers ${CMAKE_DL_LIBS}
  PRIVATE tomlplusplus::tomlplusplus PkgConfig::HDF5 SQLite::SQLite3 umfpack klu cholmod amd colamd btf suitesparseconfig)
add_subdirectory(numerics)
