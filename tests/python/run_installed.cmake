# Installs the build tree into WORK_DIR/prefix and runs CHECK with PYTHON, with only the
# installed package on PYTHONPATH (PYTHON_DIR under the prefix). Fails on any error.
#   cmake -DBINARY_DIR=... -DWORK_DIR=... -DPYTHON=... -DPYTHON_DIR=... -DCHECK=... -P this
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${prefix}
                OUTPUT_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "install failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${prefix}/${PYTHON_DIR}
                        PYTHONDONTWRITEBYTECODE=1 ${PYTHON} ${CHECK} ${prefix}
                WORKING_DIRECTORY ${WORK_DIR} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the installed package failed its check: ${rc}")
endif()
