# Fails when a header or source of the library includes a header of a higher layer. The layers,
# lowest first (CONTRIBUTING.md, "Dependencies point one way"; keep the two lists the same):
#
#   common -> model -> problem -> solver -> ocp -> agent -> comm -> sim -> io
#
# A file in include/cotrans/<layer>/ or src/<layer>/ may include "cotrans/<other>/..." only when
# <other> is its own layer or a lower one; an unknown layer directory is an error too. apps/,
# tests/, benchmarks/, tools/ and fuzz/ are above every layer and are not checked.
# Run by tests.layers_point_one_way:  cmake -DROOT=<source dir> -P check_layers.cmake
# (tests.layer_check_catches_an_upward_include runs it on tests/data/layer-violation/).
if(NOT DEFINED ROOT)
  message(FATAL_ERROR "check_layers.cmake: -DROOT=... missing")
endif()
set(_layers common model problem solver ocp agent comm sim io)

file(GLOB_RECURSE _files RELATIVE ${ROOT} ${ROOT}/include/cotrans/*.hpp ${ROOT}/src/*.cpp
     ${ROOT}/src/*.hpp)
if(NOT _files)
  message(FATAL_ERROR "check_layers.cmake: no sources under ${ROOT}/include/cotrans or ${ROOT}/src")
endif()
set(_bad "")
set(_count 0)
foreach(_f IN LISTS _files)
  set(_own "")
  if(_f MATCHES "^include/cotrans/([a-z_]+)/")
    set(_own ${CMAKE_MATCH_1})
  elseif(_f MATCHES "^src/([a-z_]+)/")
    set(_own ${CMAKE_MATCH_1})
  endif()
  if(_own STREQUAL "")
    string(APPEND _bad "\n  ${_f}: not in a layer directory (${_layers})")
    continue()
  endif()
  list(FIND _layers ${_own} _own_rank)
  if(_own_rank LESS 0)
    string(APPEND _bad "\n  ${_f}: unknown layer '${_own}' (${_layers})")
    continue()
  endif()
  math(EXPR _count "${_count} + 1")
  file(STRINGS ${ROOT}/${_f} _includes REGEX "^[ \t]*#[ \t]*include[ \t]*[\"<]cotrans/")
  foreach(_line IN LISTS _includes)
    if(NOT _line MATCHES "cotrans/([a-z_]+)/")
      string(APPEND _bad "\n  ${_f}: '${_line}' names no layer")
      continue()
    endif()
    set(_dep ${CMAKE_MATCH_1})
    list(FIND _layers ${_dep} _dep_rank)
    if(_dep_rank LESS 0)
      string(APPEND _bad "\n  ${_f}: '${_line}': unknown layer '${_dep}'")
    elseif(_dep_rank GREATER _own_rank)
      string(APPEND _bad "\n  ${_f} (${_own}) includes the higher layer ${_dep}: ${_line}")
    endif()
  endforeach()
endforeach()
if(_bad)
  message(FATAL_ERROR "check_layers.cmake: includes against the layer order "
                      "(${_layers}):${_bad}")
endif()
message(STATUS "check_layers.cmake: ${_count} files, every include points down or sideways")
