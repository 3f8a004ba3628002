# Installs the built tree to a scratch prefix, then configures, builds and runs a separate
# project that uses find_package(cotrans). Fails on any error. CONSUMER_EXE: the consumer's
# executable (default consumer); run_readme_example.cmake includes this with its own.
# UNFINDABLE: packages (comma-separated) made unfindable for the consumer, so that its configure
# fails if a component it asks for needed one of them.
# TREE_DIR: instead of BINARY_DIR, configure SOURCE_DIR into this tree of its own (kept between
# runs, so that a second run only checks it) with the cache options TREE_OPTIONS
# (comma-separated, e.g. -DCOTRANS_WITH_IPOPT=OFF) and the TREE_UNFINDABLE packages
# (comma-separated) unfindable, build it (TREE_GENERATOR, TREE_JOBS, default 2) and install that.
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
if(DEFINED TREE_DIR)
  string(REPLACE "," ";" _tree_options "${TREE_OPTIONS}")
  if(DEFINED TREE_UNFINDABLE)
    string(REPLACE "," ";" _tree_unfindable "${TREE_UNFINDABLE}")
    foreach(_p IN LISTS _tree_unfindable)
      list(APPEND _tree_options -DCMAKE_DISABLE_FIND_PACKAGE_${_p}=ON)
    endforeach()
  endif()
  set(_generator "")
  if(TREE_GENERATOR)
    set(_generator -G ${TREE_GENERATOR})
  endif()
  if(NOT DEFINED TREE_JOBS)
    set(TREE_JOBS 2)
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${TREE_DIR} ${_generator}
                          ${_tree_options}
                  RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "configure of ${TREE_DIR} failed: ${rc}")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${TREE_DIR} --parallel ${TREE_JOBS}
                  RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "build of ${TREE_DIR} failed: ${rc}")
  endif()
  set(BINARY_DIR ${TREE_DIR})
endif()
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
