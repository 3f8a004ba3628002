# Installs the built tree to a scratch prefix, then configures, builds and runs a separate
# project that uses find_package(cotrans). Fails on any error. CONSUMER_EXE: the consumer's
# executable (default consumer); run_readme_example.cmake includes this with its own.
# UNFINDABLE: packages (comma-separated) made unfindable for the consumer, so that its configure
# fails if a component it asks for needed one of them.
if(NOT DEFINED CONSUMER_EXE)
  set(CONSUMER_EXE consumer)
endif()
set(_extra "")
if(DEFINED UNFINDABLE)
  string(REPLACE "," ";" _unfindable "${UNFINDABLE}")
  foreach(_p IN LISTS _unfindable)
    list(APPEND _extra -DCMAKE_DISABLE_FIND_PACKAGE_${_p}=ON)
  endforeach()
endif()
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${prefix}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "install failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${WORK_DIR}/build
                        -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release ${_extra}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "consumer configure failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "consumer build failed: ${rc}")
endif()
# CONSUMER_EXE may name several executables, comma-separated: each must exit 0
string(REPLACE "," ";" _exes "${CONSUMER_EXE}")
foreach(_exe IN LISTS _exes)
  execute_process(COMMAND ${WORK_DIR}/build/${_exe} RESULT_VARIABLE rc OUTPUT_VARIABLE out)
  message(STATUS "${_exe}:\n${out}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer ${_exe} failed: ${rc}")
  endif()
endforeach()
