# The Python package's tests (docs/python.md): pytest under Debian's /usr/bin/python3 (the
# interpreter the module is built for, python/CMakeLists.txt), one CTest per test file, with the
# build tree's package on PYTHONPATH. Each one well under a second or two: tier unit.
set(_py_env
  PYTHONPATH=${COTRANS_PYTHON_BUILD_DIR}
  PYTHONDONTWRITEBYTECODE=1
  COTRANS_SOURCE_DIR=${PROJECT_SOURCE_DIR}
  COTRANS_PYTHON=${Python_EXECUTABLE})
if(COTRANS_BUILD_APPS)
  list(APPEND _py_env COTRANS_CLI=$<TARGET_FILE:cotrans_cli>)
endif()
set(_py_tests)
foreach(_name scenario robot run)
  add_test(NAME python.${_name}
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
            ${CMAKE_CURRENT_SOURCE_DIR}/test_${_name}.py
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  list(APPEND _py_tests python.${_name})
endforeach()
# docs/python.md's ```python blocks, run in order as one program: the documented example works
add_test(NAME python.docs_example
  COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_doc_blocks.py
          ${PROJECT_SOURCE_DIR}/docs/python.md
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
list(APPEND _py_tests python.docs_example)
set_tests_properties(${_py_tests} PROPERTIES ENVIRONMENT "${_py_env}" TIMEOUT 300)
cotrans_tier(unit ${_py_tests})

# the installed package: `cmake --install` into a scratch prefix, then imported from there alone
add_test(NAME install.python_package
  COMMAND ${CMAKE_COMMAND} -DBINARY_DIR=${PROJECT_BINARY_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/installed
          -DPYTHON=${Python_EXECUTABLE} -DPYTHON_DIR=${COTRANS_PYTHON_INSTALL_DIR}
          -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/check_installed.py
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_installed.cmake)
set_tests_properties(install.python_package PROPERTIES TIMEOUT 600)
cotrans_tier(long install.python_package)
