# The Python package `cotrans` (docs/python.md): the compiled module _cotrans (pybind11) and the
# pure-Python wrapper python/cotrans/. In the build tree both land in ${PROJECT_BINARY_DIR}/python
# (PYTHONPATH=build/release/python), installed under COTRANS_PYTHON_INSTALL_DIR.
#
# Debian's interpreter and its packages (pybind11-dev, python3-numpy, python3-pytest) only:
# /usr/bin/python3, never the first python3 on PATH (a pyenv shim here cannot see them).
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python the bindings are built for")
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 REQUIRED CONFIG)

set(COTRANS_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "where the package cotrans/ is installed, relative to the install prefix")
set(COTRANS_PYTHON_BUILD_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL
    "the package in the build tree (PYTHONPATH for the tests)")

# NO_EXTRAS: no link-time optimisation (the libraries are not built for it; a serial LTO link
# takes a minute)
pybind11_add_module(_cotrans MODULE NO_EXTRAS
  src/module.cpp
  src/scenario_bindings.cpp
  src/robot_bindings.cpp
  src/run_bindings.cpp)
target_link_libraries(_cotrans PRIVATE cotrans yaml-cpp cotrans_warnings)
target_compile_definitions(_cotrans PRIVATE COTRANS_VERSION="${PROJECT_VERSION}")
if(COTRANS_WITH_MUJOCO)
  target_link_libraries(_cotrans PRIVATE cotrans_mujoco)
  target_compile_definitions(_cotrans PRIVATE COTRANS_PYTHON_WITH_MUJOCO)
endif()
set_target_properties(_cotrans PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${COTRANS_PYTHON_BUILD_DIR}/cotrans)

# the pure-Python part, copied next to the module whenever it changes
set(_py_sources cotrans/__init__.py)
set(_py_outputs)
foreach(_f ${_py_sources})
  add_custom_command(OUTPUT ${COTRANS_PYTHON_BUILD_DIR}/${_f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${_f} ${COTRANS_PYTHON_BUILD_DIR}/${_f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${_f})
  list(APPEND _py_outputs ${COTRANS_PYTHON_BUILD_DIR}/${_f})
endforeach()
add_custom_target(cotrans_python_sources ALL DEPENDS ${_py_outputs})
add_dependencies(_cotrans cotrans_python_sources)

install(TARGETS _cotrans LIBRARY DESTINATION ${COTRANS_PYTHON_INSTALL_DIR}/cotrans)
install(FILES ${_py_sources} DESTINATION ${COTRANS_PYTHON_INSTALL_DIR}/cotrans)
