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
