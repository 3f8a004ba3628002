# The README's C++ example as an outside project: takes the first ```cmake block of README.md
# (the consumer's CMakeLists.txt) and the first ```cpp block (its main.cpp), installs the built
# tree to a scratch prefix, builds the example against the installed package and runs it. Fails
# when a block is missing, or any step fails, or the example exits non-zero (it exits 0 only
# when the run converged and every hard constraint held).
#   cmake -DSOURCE_DIR=<repo> -DBINARY_DIR=<build> -DWORK_DIR=<scratch> -P run_readme_example.cmake
foreach(_v SOURCE_DIR BINARY_DIR WORK_DIR)
  if(NOT DEFINED ${_v})
    message(FATAL_ERROR "run_readme_example.cmake: -D${_v}=... missing")
  endif()
endforeach()
file(READ ${SOURCE_DIR}/README.md _readme)

# the body of the first fenced block whose opening line is exactly ```<lang>
function(readme_block lang out)
  string(FIND "${_readme}" "\n```${lang}\n" _begin)
  if(_begin EQUAL -1)
    message(FATAL_ERROR "README.md has no ```${lang} block")
  endif()
  string(LENGTH "\n```${lang}\n" _fence)
  math(EXPR _begin "${_begin} + ${_fence}")
  string(SUBSTRING "${_readme}" ${_begin} -1 _rest)
  string(FIND "${_rest}" "\n```" _end)
  if(_end EQUAL -1)
    message(FATAL_ERROR "README.md: the ```${lang} block is not closed")
  endif()
  math(EXPR _end "${_end} + 1")  # keep the last line's newline
  string(SUBSTRING "${_rest}" 0 ${_end} _body)
  set(${out} "${_body}" PARENT_SCOPE)
endfunction()

readme_block(cmake _cmakelists)
readme_block(cpp _main)
if(NOT _cmakelists MATCHES "find_package\\(cotrans")
  message(FATAL_ERROR "README.md: the first ```cmake block does not find_package(cotrans)")
endif()
if(NOT _cmakelists MATCHES "add_executable\\(([A-Za-z0-9_.+-]+)[ \t\n]+main\\.cpp")
  message(FATAL_ERROR "README.md: the first ```cmake block has no add_executable(<name> main.cpp)")
endif()
set(_exe ${CMAKE_MATCH_1})

# the consumer's sources beside WORK_DIR (run_consumer.cmake starts by removing WORK_DIR)
set(_src ${WORK_DIR}_src)
file(REMOVE_RECURSE ${_src})
file(WRITE ${_src}/CMakeLists.txt "${_cmakelists}")
file(WRITE ${_src}/main.cpp "${_main}")
message(STATUS "README.md's example: ${_src} (executable ${_exe})")

set(CONSUMER_DIR ${_src})
set(CONSUMER_EXE ${_exe})
include(${CMAKE_CURRENT_LIST_DIR}/run_consumer.cmake)
