# The Python package `rotorkit` (python/README.md): a pybind11 module over the kernel, built into
# build/python/rotorkit/ beside its __init__.py, against Debian's interpreter /usr/bin/python3
# (the one whose python3-numpy, python3-pandas and python3-pytest ./rk installs; a pyenv or venv
# python3 first on PATH is not it).
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the rotorkit package is built for")
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)  # Debian's pybind11-dev; with Python3 found it uses that (FindPython mode)

set(ROTORKIT_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/rotorkit)
# NO_EXTRAS: no link-time optimisation or stripping (a debuggable module, built as fast as the rest).
pybind11_add_module(rotorkit_python MODULE NO_EXTRAS rotorkit_module.cpp)
target_link_libraries(rotorkit_python PRIVATE rotorkit::kernel)
# _rotorkit.cpython-*.so in the package folder. It finds librotorkit.so through its build RPATH
# (build/lib), and the kernel loads the plugins from lib/rotorkit/ beside that library, so no
# environment variable is needed.
set_target_properties(rotorkit_python PROPERTIES OUTPUT_NAME _rotorkit LIBRARY_OUTPUT_DIRECTORY ${ROTORKIT_PYTHON_DIR})
# __init__.py beside it (copied again whenever it changes: configure_file re-runs CMake then).
configure_file(rotorkit/__init__.py ${ROTORKIT_PYTHON_DIR}/__init__.py COPYONLY)

if(ROTORKIT_BUILD_TESTS)
  # Not in the sanitizer build: an ASan-built module loads into /usr/bin/python3 only with libasan
  # preloaded (LD_PRELOAD), and then ASan reports the interpreter's own never-freed allocations as
  # leaks; the C++ it runs is the kernel's, which the sanitizer pass tests through the C++ tests.
  if(NOT ROTORKIT_SANITIZE)
    add_test(NAME python_package
      COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(python_package PROPERTIES
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;ROTORKIT_CLI=$<TARGET_FILE:rotorkit_cli>;ROTORKIT_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
  endif()
endif()
