# cmake -DDIR=<dir> -P check_run_outputs.cmake: every output of `cotrans run` (paper scenario,
# 3 agents) exists in DIR and is not empty.
set(files summary.json trajectory.csv solves.csv scenario.yaml plot_run.py object_states.png obstacle_function.png
    path_top.png path_side.png clearance.png margins.png)
foreach(i 1 2 3)
  list(APPEND files errors_agent${i}.png inputs_agent${i}.png)
endforeach()
foreach(f ${files})
  if(NOT EXISTS ${DIR}/${f})
    message(FATAL_ERROR "missing ${DIR}/${f}")
  endif()
  file(SIZE ${DIR}/${f} size)
  if(size EQUAL 0)
    message(FATAL_ERROR "empty ${DIR}/${f}")
  endif()
endforeach()
list(LENGTH files n)
message(STATUS "all ${n} outputs present in ${DIR}")
