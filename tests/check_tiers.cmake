# Fails when a CTest of the build in BINARY_DIR has none of the tier labels (tests/CMakeLists.txt,
# cotrans_tier). Run by tests.every_test_has_a_tier:
#   cmake -DCTEST=<ctest> -DBINARY_DIR=<build dir> -P check_tiers.cmake
foreach(_v CTEST BINARY_DIR)
  if(NOT DEFINED ${_v})
    message(FATAL_ERROR "check_tiers.cmake: -D${_v}=... missing")
  endif()
endforeach()
# -LE lists the tests none of whose labels matches: those without a tier
execute_process(COMMAND ${CTEST} --test-dir ${BINARY_DIR} -N
                        -LE "^(unit|closed_loop|long|realtime_dds)$"
                RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "check_tiers.cmake: ctest -N failed (${_rc}): ${_err}")
endif()
if(NOT _out MATCHES "Total Tests: ([0-9]+)")
  message(FATAL_ERROR "check_tiers.cmake: no test count in the output of ctest -N:\n${_out}")
endif()
set(_count ${CMAKE_MATCH_1})
if(NOT _count EQUAL 0)
  string(REGEX MATCHALL "Test +#[0-9]+: [^\n]+" _untiered "${_out}")
  string(REPLACE ";" "\n  " _untiered "${_untiered}")
  message(FATAL_ERROR "${_count} test(s) without a tier label (unit, closed_loop, long, "
                      "realtime_dds; tests/CMakeLists.txt, cotrans_tier):\n  ${_untiered}")
endif()
# and every test has a tier: the counts per tier add up (a test in two tiers would run twice
# in .ci/run's per-tier report)
execute_process(COMMAND ${CTEST} --test-dir ${BINARY_DIR} -N OUTPUT_VARIABLE _all)
string(REGEX MATCH "Total Tests: ([0-9]+)" _m "${_all}")
set(_total ${CMAKE_MATCH_1})
set(_sum 0)
foreach(_tier unit closed_loop long realtime_dds)
  execute_process(COMMAND ${CTEST} --test-dir ${BINARY_DIR} -N -L "^${_tier}$" OUTPUT_VARIABLE _o)
  string(REGEX MATCH "Total Tests: ([0-9]+)" _m "${_o}")
  math(EXPR _sum "${_sum} + ${CMAKE_MATCH_1}")
  message(STATUS "${_tier}: ${CMAKE_MATCH_1} tests")
endforeach()
if(NOT _sum EQUAL _total)
  message(FATAL_ERROR "the tiers hold ${_sum} tests, the suite ${_total}: a test has two tiers")
endif()
message(STATUS "all ${_total} tests have exactly one tier")
