add_test(NAME apps.cotrans_default_runs_main_job COMMAND cotrans_cli)
set_tests_properties(apps.cotrans_default_runs_main_job PROPERTIES TIMEOUT 600
  PASS_REGULAR_EXPRESSION "All model checks passed")
add_test(NAME apps.cotrans_check_model
  COMMAND cotrans_cli check-model --mujoco-states 10 --energy-seconds 1)
add_test(NAME apps.cotrans_bad_option_exits_2
  COMMAND sh -c "$<TARGET_FILE:cotrans_cli> --no-such-option; test $? -eq 2")
add_test(NAME apps.cotrans_bad_value_exits_2
  COMMAND sh -c "$<TARGET_FILE:cotrans_cli> check-model --mujoco-states -3; test $? -eq 2")
add_test(NAME apps.cotrans_mjcf COMMAND cotrans_cli mjcf --agent 2)
set_tests_properties(apps.cotrans_mjcf PROPERTIES PASS_REGULAR_EXPRESSION "<mujoco model=\"agent2\">")

# cotrans run: outputs (summary.json, trajectory.csv, figures) in --out, and bad values exit 2.
# The 0.5 s run does not converge, so it exits 1 by design; 0 or 1 is accepted here.
set(_run_dir ${CMAKE_CURRENT_BINARY_DIR}/run_outputs)
add_test(NAME apps.cotrans_run_writes_outputs
  COMMAND sh -c "rm -rf '${_run_dir}'; $<TARGET_FILE:cotrans_cli> run --duration 0.5 --out '${_run_dir}'; rc=$?; test $rc -eq 0 -o $rc -eq 1")
set_tests_properties(apps.cotrans_run_writes_outputs PROPERTIES TIMEOUT 300
  FIXTURES_SETUP cotrans_run_outputs)
add_test(NAME apps.cotrans_run_outputs_exist
  COMMAND ${CMAKE_COMMAND} -DDIR=${_run_dir} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_run_outputs.cmake)
set_tests_properties(apps.cotrans_run_outputs_exist PROPERTIES FIXTURES_REQUIRED cotrans_run_outputs)
# exit 2, and the message lists the valid names
add_test(NAME apps.cotrans_run_bad_solver_exits_2
  COMMAND sh -c "out=$($<TARGET_FILE:cotrans_cli> run --duration 0.5 --solver nosuch 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q ipopt")
add_test(NAME apps.cotrans_run_bad_controller_exits_2
  COMMAND sh -c "$<TARGET_FILE:cotrans_cli> run --duration 0.5 --controller nosuch; test $? -eq 2")
