# Compares two runs' summary.json: each dot-separated PATHS entry must agree within REL_TOL
# relative to the reference (|a - b| <= REL_TOL |a|).
# Usage: cmake -DREFERENCE=a/summary.json -DCANDIDATE=b/summary.json
#              -DPATHS="closed_loop_cost.total;closed_loop_cost.tracking" -DREL_TOL=0.02 -P this
foreach(f REFERENCE CANDIDATE)
  if(NOT EXISTS "${${f}}")
    message(FATAL_ERROR "no summary: ${${f}}")
  endif()
endforeach()
file(READ "${REFERENCE}" ref)
file(READ "${CANDIDATE}" cand)
set(failed 0)
foreach(path IN LISTS PATHS)
  string(REPLACE "." ";" keys "${path}")
  string(JSON a ERROR_VARIABLE e1 GET "${ref}" ${keys})
  string(JSON b ERROR_VARIABLE e2 GET "${cand}" ${keys})
  if(e1 OR e2)
    message(SEND_ERROR "${path}: missing (${e1} ${e2})")
    set(failed 1)
    continue()
  endif()
  # CMake has no floating-point arithmetic: Debian's python3 (always there: the plots need it)
  execute_process(
    COMMAND /usr/bin/python3 -c
      "import sys; a=float(sys.argv[1]); b=float(sys.argv[2]); t=float(sys.argv[3]); d=abs(a-b)/max(abs(a),1e-300); print(f'{d:.3e}'); sys.exit(0 if d<=t else 1)"
      "${a}" "${b}" "${REL_TOL}"
    RESULT_VARIABLE rc OUTPUT_VARIABLE rel OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(rc EQUAL 0)
    message(STATUS "${path}: reference ${a}, candidate ${b}, relative difference ${rel} <= ${REL_TOL}")
  else()
    message(SEND_ERROR "${path}: reference ${a}, candidate ${b}, relative difference ${rel} > ${REL_TOL}")
    set(failed 1)
  endif()
endforeach()
if(failed)
  message(FATAL_ERROR "summaries differ: ${CANDIDATE} vs ${REFERENCE}")
endif()
