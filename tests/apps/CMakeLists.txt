# cotrans_summary_checks(<fixture> <summary.json> <test>=<golden> ...): for each pair a CTest
# <test> that checks the run's summary.json against tests/golden/<golden> (check_summary.cmake),
# requiring the run's fixture
function(cotrans_summary_checks fixture summary)
  foreach(_pair IN LISTS ARGN)
    string(FIND "${_pair}" "=" _eq)
    string(SUBSTRING "${_pair}" 0 ${_eq} _test)
    math(EXPR _from "${_eq} + 1")
    string(SUBSTRING "${_pair}" ${_from} -1 _golden)
    add_test(NAME ${_test}
      COMMAND ${CMAKE_COMMAND} -DSUMMARY=${summary}
              -DEXPECT=${PROJECT_SOURCE_DIR}/tests/golden/${_golden}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
    set_tests_properties(${_test} PROPERTIES FIXTURES_REQUIRED ${fixture})
  endforeach()
endfunction()

# The main job: `cotrans` with no argument runs the paper scenario (decentralized, the default
# solver sqp-rti) into out/paper-decentralized of its working directory; the acceptance criteria
# of issue 3 are checked on what it wrote (the golden regression on the Ipopt run below).
set(_main_dir ${CMAKE_CURRENT_BINARY_DIR}/main_job)
add_test(NAME apps.cotrans_default_runs_main_job
  COMMAND sh -c "rm -rf '${_main_dir}' && mkdir -p '${_main_dir}' && cd '${_main_dir}' && $<TARGET_FILE:cotrans_cli>")
set_tests_properties(apps.cotrans_default_runs_main_job PROPERTIES TIMEOUT 1200
  FIXTURES_SETUP cotrans_main_job)
add_test(NAME apps.paper_decentralized_acceptance
  COMMAND ${CMAKE_COMMAND} -DSUMMARY=${_main_dir}/out/paper-decentralized/summary.json
          -DEXPECT=${PROJECT_SOURCE_DIR}/tests/golden/acceptance.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
set_tests_properties(apps.paper_decentralized_acceptance PROPERTIES
  FIXTURES_REQUIRED cotrans_main_job)
# the main job under Ipopt (the reference; the main job's default solver is sqp-rti since
# 2026-12-25): its golden values, and the reference of the SQP's closed-loop cost below
set(_ipopt_dir ${CMAKE_CURRENT_BINARY_DIR}/paper_ipopt)
add_test(NAME apps.cotrans_run_paper_ipopt
  COMMAND cotrans_cli run --solver ipopt --no-plots --out ${_ipopt_dir} --overwrite)
set_tests_properties(apps.cotrans_run_paper_ipopt PROPERTIES TIMEOUT 1200
  FIXTURES_SETUP cotrans_paper_ipopt)
cotrans_summary_checks(cotrans_paper_ipopt ${_ipopt_dir}/summary.json
  apps.paper_decentralized_golden=paper_decentralized.json
  apps.paper_ipopt_acceptance=acceptance.json)

# the centralized baseline on the paper scenario, and the other shipped scenarios
# (decentralized), each checked against the acceptance criteria
set(_cen_dir ${CMAKE_CURRENT_BINARY_DIR}/paper_centralized)
add_test(NAME apps.cotrans_run_paper_centralized
  COMMAND cotrans_cli run --controller centralized --solver ipopt --no-plots --out ${_cen_dir}
          --overwrite)
set_tests_properties(apps.cotrans_run_paper_centralized PROPERTIES TIMEOUT 3000
  FIXTURES_SETUP cotrans_paper_centralized)
add_test(NAME apps.paper_centralized_acceptance
  COMMAND ${CMAKE_COMMAND} -DSUMMARY=${_cen_dir}/summary.json
          -DEXPECT=${PROJECT_SOURCE_DIR}/tests/golden/acceptance.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
set_tests_properties(apps.paper_centralized_acceptance PROPERTIES
  FIXTURES_REQUIRED cotrans_paper_centralized)
foreach(_scenario four_agents two_obstacles)
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/scenario_${_scenario})
  add_test(NAME apps.cotrans_run_${_scenario}
    COMMAND cotrans_cli run ${PROJECT_SOURCE_DIR}/scenarios/${_scenario}.yaml --solver ipopt
            --no-plots --out ${_dir} --overwrite)
  set_tests_properties(apps.cotrans_run_${_scenario} PROPERTIES TIMEOUT 1800
    FIXTURES_SETUP cotrans_run_${_scenario})
  cotrans_summary_checks(cotrans_run_${_scenario} ${_dir}/summary.json apps.${_scenario}_acceptance=acceptance.json)
endforeach()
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
# the main job's default solver is sqp-rti (docs/solvers.md, "Why sqp-rti is the default")
add_test(NAME apps.cotrans_run_default_solver_is_sqp_rti
  COMMAND sh -c "grep -q '\"solver\": \"sqp-rti\"' '${_run_dir}/summary.json'")
set_tests_properties(apps.cotrans_run_default_solver_is_sqp_rti PROPERTIES
  FIXTURES_REQUIRED cotrans_run_outputs)
# the effective scenario the run wrote is a valid scenario file that reruns
add_test(NAME apps.cotrans_effective_scenario_reruns
  COMMAND sh -c "$<TARGET_FILE:cotrans_cli> check '${_run_dir}/scenario.yaml' && $<TARGET_FILE:cotrans_cli> run '${_run_dir}/scenario.yaml' --duration 0.3 --no-plots --out '${_run_dir}/rerun' --overwrite; rc=$?; test $rc -eq 0 -o $rc -eq 1")
set_tests_properties(apps.cotrans_effective_scenario_reruns PROPERTIES FIXTURES_REQUIRED cotrans_run_outputs)
# --plant-dt overrides the scenario's plant step (summary.json says so); one that dt is not a
# whole multiple of exits 2 naming plant_dt
set(_pdt_dir ${CMAKE_CURRENT_BINARY_DIR}/run_plant_dt)
add_test(NAME apps.cotrans_run_plant_dt_override
  COMMAND sh -c "rm -rf '${_pdt_dir}'; $<TARGET_FILE:cotrans_cli> run --duration 0.3 --plant-dt 0.005 --no-plots --out '${_pdt_dir}' --overwrite; rc=$?; test $rc -eq 0 -o $rc -eq 1")
set_tests_properties(apps.cotrans_run_plant_dt_override PROPERTIES FIXTURES_SETUP cotrans_run_plant_dt)
add_test(NAME apps.cotrans_run_plant_dt_in_summary
  COMMAND ${CMAKE_COMMAND} -DSUMMARY=${_pdt_dir}/summary.json
          -DEXPECT=${PROJECT_SOURCE_DIR}/tests/golden/plant_dt_override.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
set_tests_properties(apps.cotrans_run_plant_dt_in_summary PROPERTIES FIXTURES_REQUIRED cotrans_run_plant_dt)
add_test(NAME apps.cotrans_run_bad_plant_dt_exits_2
  COMMAND sh -c "out=$($<TARGET_FILE:cotrans_cli> run --duration 0.3 --plant-dt 0.003 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q 'plant_dt'")
# exit 2, and the message lists the valid names
add_test(NAME apps.cotrans_run_bad_solver_exits_2
  COMMAND sh -c "out=$($<TARGET_FILE:cotrans_cli> run --duration 0.5 --solver nosuch 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q ipopt")
add_test(NAME apps.cotrans_run_bad_controller_exits_2
  COMMAND sh -c "$<TARGET_FILE:cotrans_cli> run --duration 0.5 --controller nosuch; test $? -eq 2")
foreach(_scenario paper four_agents two_obstacles paper_faithful chain_arms urdf_team urdf_arms_6d
                  paper_torque)
  add_test(NAME apps.cotrans_check_${_scenario}
    COMMAND cotrans_cli check ${PROJECT_SOURCE_DIR}/scenarios/${_scenario}.yaml)
  set_tests_properties(apps.cotrans_check_${_scenario} PROPERTIES
    PASS_REGULAR_EXPRESSION "scenario '${_scenario}' .*: valid")
endforeach()
# a bad file exits 2 and names the file and the field (PASS_REGULAR_EXPRESSION would ignore
# the exit code, so the shell checks both)
add_test(NAME apps.cotrans_check_bad_file_exits_2
  COMMAND sh -c "out=$($<TARGET_FILE:cotrans_cli> check ${CMAKE_CURRENT_SOURCE_DIR}/../data/bad_grasp.yaml 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q 'bad_grasp.yaml:[0-9]*: agents\\[1\\].grasp.p_EO: 3 numbers expected'")
add_test(NAME apps.cotrans_check_missing_file_exits_2
  COMMAND sh -c "out=$($<TARGET_FILE:cotrans_cli> check /no/such/scenario.yaml 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q '/no/such/scenario.yaml'")
# issue 18: `check --write-scenario --expand-robots` writes the paper scenario with its robots
# as `type: chain`; that file runs bit for bit like paper.yaml (trajectory.csv identical)
set(_exp_dir ${CMAKE_CURRENT_BINARY_DIR}/expanded_paper)
add_test(NAME apps.expanded_paper_runs_bit_identically
  COMMAND sh -c "set -e; rm -rf '${_exp_dir}'; mkdir -p '${_exp_dir}'; B='$<TARGET_FILE:cotrans_cli>'; \"$B\" check ${PROJECT_SOURCE_DIR}/scenarios/paper.yaml --write-scenario '${_exp_dir}/chains.yaml' --expand-robots; grep -q 'type: chain' '${_exp_dir}/chains.yaml'; ! grep -q planar_mobile_manipulator '${_exp_dir}/chains.yaml'; \"$B\" run --solver sqp-rti --duration 5 --no-plots --out '${_exp_dir}/presets' || test $? -eq 1; \"$B\" run '${_exp_dir}/chains.yaml' --solver sqp-rti --duration 5 --no-plots --out '${_exp_dir}/chains' || test $? -eq 1; cmp '${_exp_dir}/presets/trajectory.csv' '${_exp_dir}/chains/trajectory.csv'")
set_tests_properties(apps.expanded_paper_runs_bit_identically PROPERTIES TIMEOUT 300)
# issue 19: the paper's team read from URDF files (scenarios/urdf_team.yaml) runs the paper's
# run bit for bit (5 s, sqp-rti); from another folder too (the robots' files are found relative
# to the scenario), and its effective scenario (the URDF chains written out) reruns it
set(_urdf_dir ${CMAKE_CURRENT_BINARY_DIR}/urdf_team)
add_test(NAME apps.urdf_team_equals_paper
  COMMAND sh -c "set -e; rm -rf '${_urdf_dir}'; mkdir -p '${_urdf_dir}'; cd '${_urdf_dir}'; B='$<TARGET_FILE:cotrans_cli>'; \"$B\" run --solver sqp-rti --duration 5 --no-plots --out paper || test $? -eq 1; \"$B\" run ${PROJECT_SOURCE_DIR}/scenarios/urdf_team.yaml --solver sqp-rti --duration 5 --no-plots --out urdf || test $? -eq 1; cmp paper/trajectory.csv urdf/trajectory.csv; grep -q 'type: chain' urdf/scenario.yaml; \"$B\" run urdf/scenario.yaml --solver sqp-rti --no-plots --out again || test $? -eq 1; cmp paper/trajectory.csv again/trajectory.csv")
set_tests_properties(apps.urdf_team_equals_paper PROPERTIES TIMEOUT 300)
# issue 19: Problem 1's joint input bounds (scenarios/paper_torque.yaml): the leader's torque and
# torque-rate bounds are active (its margins at most the 5 % tightening: the OCP reached them)
# and held at every plant step, converged, under the RTI and Ipopt (20 s, about 13 s to converge)
foreach(_solver sqp-rti ipopt)
  string(REPLACE "-" "_" _s ${_solver})
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/paper_torque_${_s})
  add_test(NAME apps.paper_torque_${_s}_run
    COMMAND cotrans_cli run ${PROJECT_SOURCE_DIR}/scenarios/paper_torque.yaml --solver ${_solver}
            --duration 20 --no-plots --out ${_dir} --overwrite)
  set_tests_properties(apps.paper_torque_${_s}_run PROPERTIES TIMEOUT 900
    FIXTURES_SETUP cotrans_paper_torque_${_s})
  cotrans_summary_checks(cotrans_paper_torque_${_s} ${_dir}/summary.json
    apps.paper_torque_${_s}_held=paper_torque.json)
endforeach()
cotrans_tier(closed_loop apps.paper_torque_sqp_rti_run apps.paper_torque_sqp_rti_held)
cotrans_tier(long apps.paper_torque_ipopt_run apps.paper_torque_ipopt_held)

# issue 19: two six-axis arms from URDF carry a tray in 6-D (scenarios/urdf_arms_6d.yaml),
# decentralized under sqp-rti, on our rk4 plant and on MuJoCo: converged, every constraint held
foreach(_plant rk4 mujoco)
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/urdf_arms_6d_${_plant})
  add_test(NAME apps.urdf_arms_6d_${_plant}_run
    COMMAND cotrans_cli run ${PROJECT_SOURCE_DIR}/scenarios/urdf_arms_6d.yaml --solver sqp-rti
            --plant ${_plant} --no-plots --out ${_dir} --overwrite)
  set_tests_properties(apps.urdf_arms_6d_${_plant}_run PROPERTIES TIMEOUT 600
    FIXTURES_SETUP cotrans_urdf_arms_6d_${_plant})
  cotrans_summary_checks(cotrans_urdf_arms_6d_${_plant} ${_dir}/summary.json
    apps.urdf_arms_6d_${_plant}_held=urdf_arms_6d.json)
  cotrans_tier(closed_loop apps.urdf_arms_6d_${_plant}_run apps.urdf_arms_6d_${_plant}_held)
endforeach()
add_test(NAME apps.urdf_bad_ee_link_exits_2
  COMMAND sh -c "d='${CMAKE_CURRENT_BINARY_DIR}/urdf_bad'; rm -rf \"$d\"; mkdir -p \"$d\"; sed 's|ee_link: tool|ee_link: hand|; s|\\.\\./robots/|${PROJECT_SOURCE_DIR}/robots/|' ${PROJECT_SOURCE_DIR}/scenarios/urdf_team.yaml > \"$d/bad.yaml\"; out=$($<TARGET_FILE:cotrans_cli> check \"$d/bad.yaml\" 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q \"bad.yaml:[0-9]*: agents\\[0\\].robot.file: .*planar_mobile_manipulator.urdf: ee_link: no link 'hand' in the URDF\"")
# issue 18: the scenario.yaml a run writes (scenarioToYaml, through yaml-cpp's emitter) checks,
# and a run of it repeats the run bit for bit: the paper for 3 s with sqp-rti, then from its
# scenario.yaml (which holds the 3 s), trajectory.csv and the written scenario.yaml identical
set(_rerun_dir ${CMAKE_CURRENT_BINARY_DIR}/written_scenario_rerun)
add_test(NAME apps.written_scenario_reruns_bit_identically
  COMMAND sh -c "set -e; rm -rf '${_rerun_dir}'; B='$<TARGET_FILE:cotrans_cli>'; \"$B\" run --solver sqp-rti --duration 3 --no-plots --out '${_rerun_dir}/first' || test $? -eq 1; \"$B\" check '${_rerun_dir}/first/scenario.yaml'; \"$B\" run '${_rerun_dir}/first/scenario.yaml' --solver sqp-rti --no-plots --out '${_rerun_dir}/again' || test $? -eq 1; cmp '${_rerun_dir}/first/trajectory.csv' '${_rerun_dir}/again/trajectory.csv'; cmp '${_rerun_dir}/first/scenario.yaml' '${_rerun_dir}/again/scenario.yaml'")
set_tests_properties(apps.written_scenario_reruns_bit_identically PROPERTIES TIMEOUT 300)
add_test(NAME apps.cotrans_check_expand_robots_needs_write_scenario_exits_2
  COMMAND sh -c "out=$($<TARGET_FILE:cotrans_cli> check ${PROJECT_SOURCE_DIR}/scenarios/paper.yaml --expand-robots 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q 'needs --write-scenario'")
add_test(NAME apps.cotrans_run_bad_file_exits_2
  COMMAND sh -c "$<TARGET_FILE:cotrans_cli> run ${CMAKE_CURRENT_SOURCE_DIR}/../data/bad_grasp.yaml; test $? -eq 2")

# Issue 16: the leader's computation stalls for 1 s from t = 2 s (no input of it reaches the
# plant): the plant applies the leader's kept plan, then brakes; the followers hold; the team
# resumes and reaches the goal with every constraint held. Options of another mode exit 2.
set(_stall_dir ${CMAKE_CURRENT_BINARY_DIR}/stalled_leader)
add_test(NAME apps.cotrans_run_stalled_leader
  COMMAND cotrans_cli run --solver sqp-rti --duration 20 --stall-agent 1 --stall-at 2 --stall-for 1
          --no-plots --out ${_stall_dir} --overwrite)
set_tests_properties(apps.cotrans_run_stalled_leader PROPERTIES TIMEOUT 600
  FIXTURES_SETUP cotrans_stalled_leader)
add_test(NAME apps.stalled_leader_acceptance
  COMMAND ${CMAKE_COMMAND} -DSUMMARY=${_stall_dir}/summary.json
          -DEXPECT=${PROJECT_SOURCE_DIR}/tests/golden/acceptance.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
add_test(NAME apps.stalled_leader_kept_plan
  COMMAND ${CMAKE_COMMAND} -DSUMMARY=${_stall_dir}/summary.json
          -DEXPECT=${PROJECT_SOURCE_DIR}/tests/golden/stall_in_process.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
set_tests_properties(apps.stalled_leader_acceptance apps.stalled_leader_kept_plan PROPERTIES
  FIXTURES_REQUIRED cotrans_stalled_leader)
add_test(NAME apps.cotrans_run_stall_factor_in_process_exits_2
  COMMAND sh -c "out=$($<TARGET_FILE:cotrans_cli> run --duration 0.5 --stall-agent 1 --stall-for 1 --stall-factor 2 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q 'stall-factor'")
add_test(NAME apps.cotrans_run_pace_in_process_exits_2
  COMMAND sh -c "$<TARGET_FILE:cotrans_cli> run --duration 0.5 --pace 1; test $? -eq 2")
add_test(NAME apps.cotrans_run_stall_at_without_agent_exits_2
  COMMAND sh -c "out=$($<TARGET_FILE:cotrans_cli> run --duration 0.5 --stall-at 2 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q 'needs --stall-agent'")
add_test(NAME apps.cotrans_run_stall_bad_agent_exits_2
  COMMAND sh -c "$<TARGET_FILE:cotrans_cli> run --duration 0.5 --stall-agent 4 --stall-for 1; test $? -eq 2")
add_test(NAME apps.cotrans_run_stall_centralized_exits_2
  COMMAND sh -c "$<TARGET_FILE:cotrans_cli> run --duration 0.5 --controller centralized --stall-agent 1 --stall-for 1; test $? -eq 2")

# Issue 16, leader failover in process: the leader is killed at t = 5 s of simulated time; agent 2
# takes the leader's FHOCP over at 5.1 s carrying the dead robot (passive) with renormalized
# shares, and the team reaches the goal with every constraint held. Bad kill options exit 2.
set(_kill_dir ${CMAKE_CURRENT_BINARY_DIR}/killed_leader)
add_test(NAME apps.cotrans_run_killed_leader
  COMMAND cotrans_cli run --solver sqp-rti --kill-agent 1 --kill-at 5 --no-plots
          --out ${_kill_dir} --overwrite)
set_tests_properties(apps.cotrans_run_killed_leader PROPERTIES TIMEOUT 600
  FIXTURES_SETUP cotrans_killed_leader)
add_test(NAME apps.killed_leader_acceptance
  COMMAND ${CMAKE_COMMAND} -DSUMMARY=${_kill_dir}/summary.json
          -DEXPECT=${PROJECT_SOURCE_DIR}/tests/golden/acceptance.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
add_test(NAME apps.killed_leader_failover
  COMMAND ${CMAKE_COMMAND} -DSUMMARY=${_kill_dir}/summary.json
          -DEXPECT=${PROJECT_SOURCE_DIR}/tests/golden/failover_in_process.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
set_tests_properties(apps.killed_leader_acceptance apps.killed_leader_failover PROPERTIES
  FIXTURES_REQUIRED cotrans_killed_leader)
# the same with Ipopt: a 60 s run of about 20 s wall time, in `long`
set(_kill_ipopt_dir ${CMAKE_CURRENT_BINARY_DIR}/killed_leader_ipopt)
add_test(NAME apps.cotrans_run_killed_leader_ipopt
  COMMAND cotrans_cli run --solver ipopt --kill-agent 1 --kill-at 5 --no-plots
          --out ${_kill_ipopt_dir} --overwrite)
set_tests_properties(apps.cotrans_run_killed_leader_ipopt PROPERTIES TIMEOUT 900
  FIXTURES_SETUP cotrans_killed_leader_ipopt)
add_test(NAME apps.killed_leader_ipopt_acceptance
  COMMAND ${CMAKE_COMMAND} -DSUMMARY=${_kill_ipopt_dir}/summary.json
          -DEXPECT=${PROJECT_SOURCE_DIR}/tests/golden/acceptance.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
add_test(NAME apps.killed_leader_ipopt_failover
  COMMAND ${CMAKE_COMMAND} -DSUMMARY=${_kill_ipopt_dir}/summary.json
          -DEXPECT=${PROJECT_SOURCE_DIR}/tests/golden/failover_in_process.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
set_tests_properties(apps.killed_leader_ipopt_acceptance apps.killed_leader_ipopt_failover
  PROPERTIES FIXTURES_REQUIRED cotrans_killed_leader_ipopt)
add_test(NAME apps.cotrans_run_kill_without_kill_at_exits_2
  COMMAND sh -c "out=$($<TARGET_FILE:cotrans_cli> run --duration 0.5 --kill-agent 1 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q 'needs --kill-at'")
add_test(NAME apps.cotrans_run_kill_at_without_agent_exits_2
  COMMAND sh -c "out=$($<TARGET_FILE:cotrans_cli> run --duration 0.5 --kill-at 2 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q 'needs --kill-agent'")
add_test(NAME apps.cotrans_run_restart_before_kill_exits_2
  COMMAND sh -c "out=$($<TARGET_FILE:cotrans_cli> run --duration 0.5 --kill-agent 1 --kill-at 2 --restart-at 1 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q 'restart-at'")
add_test(NAME apps.cotrans_run_kill_bad_agent_exits_2
  COMMAND sh -c "$<TARGET_FILE:cotrans_cli> run --duration 0.5 --kill-agent 4 --kill-at 1; test $? -eq 2")
add_test(NAME apps.cotrans_run_kill_centralized_exits_2
  COMMAND sh -c "$<TARGET_FILE:cotrans_cli> run --duration 0.5 --controller centralized --kill-agent 1 --kill-at 1; test $? -eq 2")

# The structure-exploiting solvers (issue 4): the paper scenario with full SQP and with
# real-time iterations meets every acceptance criterion, and its closed-loop cost is within 2%
# of Ipopt's run (apps.cotrans_run_paper_ipopt above).
foreach(_solver sqp sqp-rti)
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/paper_${_solver})
  add_test(NAME apps.cotrans_run_paper_${_solver}
    COMMAND cotrans_cli run --solver ${_solver} --no-plots --out ${_dir} --overwrite)
  set_tests_properties(apps.cotrans_run_paper_${_solver} PROPERTIES TIMEOUT 1800
    FIXTURES_SETUP cotrans_paper_${_solver})
  add_test(NAME apps.paper_${_solver}_acceptance
    COMMAND ${CMAKE_COMMAND} -DSUMMARY=${_dir}/summary.json
            -DEXPECT=${PROJECT_SOURCE_DIR}/tests/golden/acceptance.json
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
  add_test(NAME apps.paper_${_solver}_cost_within_2_percent_of_ipopt
    COMMAND ${CMAKE_COMMAND} -DREFERENCE=${_ipopt_dir}/summary.json
            -DCANDIDATE=${_dir}/summary.json
            "-DPATHS=closed_loop_cost.total;closed_loop_cost.tracking;closed_loop_cost.input"
            -DREL_TOL=0.02 -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_summaries.cmake)
  set_tests_properties(apps.paper_${_solver}_acceptance PROPERTIES
    FIXTURES_REQUIRED cotrans_paper_${_solver})
  set_tests_properties(apps.paper_${_solver}_cost_within_2_percent_of_ipopt PROPERTIES
    FIXTURES_REQUIRED "cotrans_paper_${_solver};cotrans_paper_ipopt")
endforeach()
# the centralized baseline with real-time iterations
set(_dir ${CMAKE_CURRENT_BINARY_DIR}/paper_centralized_sqp-rti)
add_test(NAME apps.cotrans_run_paper_centralized_sqp-rti
  COMMAND cotrans_cli run --controller centralized --solver sqp-rti --no-plots --out ${_dir} --overwrite)
set_tests_properties(apps.cotrans_run_paper_centralized_sqp-rti PROPERTIES TIMEOUT 1800
  FIXTURES_SETUP cotrans_paper_centralized_rti)
add_test(NAME apps.paper_centralized_sqp-rti_acceptance
  COMMAND ${CMAKE_COMMAND} -DSUMMARY=${_dir}/summary.json
          -DEXPECT=${PROJECT_SOURCE_DIR}/tests/golden/acceptance.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
set_tests_properties(apps.paper_centralized_sqp-rti_acceptance PROPERTIES
  FIXTURES_REQUIRED cotrans_paper_centralized_rti)
# the other shipped scenarios with real-time iterations (chain_arms only so: it is the paper's
# run, about 3 s)
foreach(_scenario four_agents two_obstacles chain_arms)
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/scenario_${_scenario}_sqp-rti)
  add_test(NAME apps.cotrans_run_${_scenario}_sqp-rti
    COMMAND cotrans_cli run ${PROJECT_SOURCE_DIR}/scenarios/${_scenario}.yaml --solver sqp-rti
            --no-plots --out ${_dir} --overwrite)
  set_tests_properties(apps.cotrans_run_${_scenario}_sqp-rti PROPERTIES TIMEOUT 1800
    FIXTURES_SETUP cotrans_run_${_scenario}_rti)
  cotrans_summary_checks(cotrans_run_${_scenario}_rti ${_dir}/summary.json apps.${_scenario}_sqp-rti_acceptance=acceptance.json)
endforeach()

# MuJoCo as the plant (issue 5). The paper scenario on MuJoCo (real-time iterations) meets every
# acceptance bound at every MuJoCo step and keeps the welds within 1 mm. With the plant's masses
# and inertias 20% off the controllers' model (heavier, lighter, and a seeded +-20% draw per
# body) the object still reaches the goal within 5 cm with every constraint held. The mismatch
# scenarios are the shipped paper.yaml with a plant section appended.
set(_dir ${CMAKE_CURRENT_BINARY_DIR}/paper_mujoco)
add_test(NAME apps.cotrans_run_paper_mujoco
  COMMAND cotrans_cli run --plant mujoco --solver sqp-rti --no-plots --out ${_dir} --overwrite)
set_tests_properties(apps.cotrans_run_paper_mujoco PROPERTIES TIMEOUT 1800
  FIXTURES_SETUP cotrans_paper_mujoco)
foreach(_expect acceptance mujoco_welds)
  cotrans_summary_checks(cotrans_paper_mujoco ${_dir}/summary.json apps.paper_mujoco_${_expect}=${_expect}.json)
endforeach()
# offset-free control on and speed bounds 8% tighter (docs/plants.md: without them the +-20%
# plants end 0.8 to 9 m off)
file(READ ${PROJECT_SOURCE_DIR}/scenarios/paper.yaml _paper_yaml)
string(REPLACE "\ncontroller:\n" "\ncontroller:\n  disturbance_gain: 0.5\n" _paper_yaml "${_paper_yaml}")
string(REGEX REPLACE "\n  speed_margin: [^\n]*" "\n  speed_margin: 0.08" _paper_yaml "${_paper_yaml}")
set(_mismatch_heavy "  mismatch: {mass_scale: 1.2, inertia_scale: 1.2}\n")
set(_mismatch_light "  mismatch: {mass_scale: 0.8, inertia_scale: 0.8}\n")
set(_mismatch_seeded "  mismatch: {range: 0.2}\n  seed: 5\n")
# everything at once: the seeded draw, joint damping and dry friction, measurement noise
set(_mismatch_disturbed "  mismatch: {range: 0.2}\n  seed: 5\n  joint_damping: 0.05\n  joint_friction: 0.02\n  noise: {q: 1.0e-4, qd: 1.0e-3}\n")
foreach(_case heavy light seeded disturbed)
  set(_yaml ${CMAKE_CURRENT_BINARY_DIR}/paper_mujoco_${_case}.yaml)
  file(WRITE ${_yaml} "${_paper_yaml}\nplant:\n  type: mujoco\n${_mismatch_${_case}}")
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/paper_mujoco_${_case})
  # exit 1 (not converged to 1e-2) is allowed: the bound under mismatch is 5e-2, checked next
  add_test(NAME apps.cotrans_run_paper_mujoco_${_case}
    COMMAND sh -c "$<TARGET_FILE:cotrans_cli> run '${_yaml}' --solver sqp-rti --no-plots --out '${_dir}' --overwrite; rc=$?; test $rc -eq 0 -o $rc -eq 1")
  set_tests_properties(apps.cotrans_run_paper_mujoco_${_case} PROPERTIES TIMEOUT 1800
    FIXTURES_SETUP cotrans_paper_mujoco_${_case})
  cotrans_summary_checks(cotrans_paper_mujoco_${_case} ${_dir}/summary.json apps.paper_mujoco_${_case}_mismatch_acceptance=acceptance_mismatch.json)
endforeach()
# cotrans render: key frames and the videos of a finished run
add_test(NAME apps.cotrans_render_writes_frames_and_video
  COMMAND sh -c "$<TARGET_FILE:cotrans_cli> render '${CMAKE_CURRENT_BINARY_DIR}/paper_mujoco' && test -s '${CMAKE_CURRENT_BINARY_DIR}/paper_mujoco/render/keyframe_0.png' && test -s '${CMAKE_CURRENT_BINARY_DIR}/paper_mujoco/render/keyframe_4.png' && test -s '${CMAKE_CURRENT_BINARY_DIR}/paper_mujoco/render/run.mp4' && test -s '${CMAKE_CURRENT_BINARY_DIR}/paper_mujoco/render/run.gif'")
set_tests_properties(apps.cotrans_render_writes_frames_and_video PROPERTIES TIMEOUT 900
  FIXTURES_REQUIRED cotrans_paper_mujoco)
add_test(NAME apps.cotrans_run_bad_plant_exits_2
  COMMAND sh -c "$<TARGET_FILE:cotrans_cli> run --duration 0.5 --plant bullet; test $? -eq 2")
# run --video on a short MuJoCo run renders at the end (exit 1: a 0.5 s run does not converge)
set(_dir ${CMAKE_CURRENT_BINARY_DIR}/run_video)
add_test(NAME apps.cotrans_run_video_renders_at_the_end
  COMMAND sh -c "rm -rf '${_dir}'; $<TARGET_FILE:cotrans_cli> run --duration 0.5 --plant mujoco --solver sqp-rti --no-plots --video --out '${_dir}' --overwrite; rc=$?; test $rc -eq 0 -o $rc -eq 1 && test -s '${_dir}/render/keyframe_0.png' && test -s '${_dir}/render/run.mp4' && grep -q '\"plant\": \"mujoco\"' '${_dir}/summary.json'")
set_tests_properties(apps.cotrans_run_video_renders_at_the_end PROPERTIES TIMEOUT 600)
# offset-free control is built for the decentralized controller: the centralized one exits 2
add_test(NAME apps.cotrans_run_centralized_rejects_disturbance_gain
  COMMAND sh -c "out=$($<TARGET_FILE:cotrans_cli> run '${CMAKE_CURRENT_BINARY_DIR}/paper_mujoco_heavy.yaml' --controller centralized --duration 0.3 --no-plots --out '${CMAKE_CURRENT_BINARY_DIR}/centralized_rejects' 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q 'controller.disturbance_gain'")
# Issue 17: results never lost or misplaced, command-line values checked. Every test here stops
# before or after a 0.3 s run, so they are all fast (unit).
file(READ ${PROJECT_SOURCE_DIR}/scenarios/paper.yaml _paper_src)
set(_issue17 ${CMAKE_CURRENT_BINARY_DIR}/issue17)
file(MAKE_DIRECTORY ${_issue17})
string(REGEX REPLACE "\nname: [^\n]*" "\nname: ../../x" _yaml "${_paper_src}")
file(WRITE ${_issue17}/name_dotdot.yaml "${_yaml}")
string(REGEX REPLACE "\nname: [^\n]*" "\nname: /abs/path" _yaml "${_paper_src}")
file(WRITE ${_issue17}/name_abs.yaml "${_yaml}")
string(REGEX REPLACE "\nname: [^\n]*" "\nname: \"a\\\\nb\"" _yaml "${_paper_src}")
file(WRITE ${_issue17}/name_newline.yaml "${_yaml}")
string(REGEX REPLACE "\nduration: [^\n]*" "\nduration: 214748364.8" _yaml "${_paper_src}")
file(WRITE ${_issue17}/duration_overflow.yaml "${_yaml}")
string(REGEX REPLACE "\ndt: [^\n]*" "\ndt: 0.5" _yaml "${_paper_src}")
file(WRITE ${_issue17}/dt_half.yaml "${_yaml}")
set(_bin $<TARGET_FILE:cotrans_cli>)
# a scenario name is a directory name: a path, a newline, a NUL is refused naming the field,
# and `run` writes nothing anywhere (the sandbox is two levels deep: ../../x would be in it)
foreach(_case dotdot abs newline)
  add_test(NAME apps.cotrans_check_refuses_name_${_case}
    COMMAND sh -c "out=$(${_bin} check '${_issue17}/name_${_case}.yaml' 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q 'name_${_case}.yaml:[0-9]*: name: '")
  add_test(NAME apps.cotrans_run_refuses_name_${_case}
    COMMAND sh -c "rm -rf '${_issue17}/sandbox_${_case}' && mkdir -p '${_issue17}/sandbox_${_case}/a/b' && cd '${_issue17}/sandbox_${_case}/a/b' && ${_bin} run '${_issue17}/name_${_case}.yaml' --duration 0.3 --no-plots; rc=$?; test $rc -eq 2 && test -z \"$(ls -A '${_issue17}/sandbox_${_case}/a/b')\" && test ! -e '${_issue17}/sandbox_${_case}/x-decentralized' && test ! -e /abs")
endforeach()
add_test(NAME apps.cotrans_check_refuses_step_overflow
  COMMAND sh -c "out=$(${_bin} check '${_issue17}/duration_overflow.yaml' 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q 'duration: value in .* expected, got 2.1'")
# input files: a device, a directory, a FIFO are refused at once, naming the file
add_test(NAME apps.cotrans_check_refuses_special_files
  COMMAND sh -c "rm -f '${_issue17}/fifo.yaml' && mkfifo '${_issue17}/fifo.yaml' && for f in /dev/zero '${_issue17}' '${_issue17}/fifo.yaml'; do out=$(${_bin} check \"$f\" 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q -F \"$f\" || exit 1; done")
set_tests_properties(apps.cotrans_check_refuses_special_files PROPERTIES TIMEOUT 30)
# numbers on the command line: nan, inf, hex, trailing junk, 0 steps, options of another mode
add_test(NAME apps.cotrans_cli_values_checked
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_values.sh ${_bin} ${_issue17}/cli_values
          ${_issue17}/dt_half.yaml)
# issue 20: the scaling study, small (docs/scaling.md); bad options exit 2
add_test(NAME apps.bench_scaling_small
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/bench_scaling.sh ${_bin}
          ${CMAKE_CURRENT_BINARY_DIR}/issue20/bench_scaling)
cotrans_tier(closed_loop apps.bench_scaling_small)
# --out: a file, a non-empty directory without --overwrite, an output name taken by a directory:
# exit 2 before the run, nothing touched
add_test(NAME apps.cotrans_run_out_checked_before_the_run
  COMMAND sh -c "d='${_issue17}/out_checks'; rm -rf \"$d\"; mkdir -p \"$d/full\" \"$d/taken/summary.json\" && touch \"$d/file\" \"$d/full/notes.txt\" && out=$(${_bin} run --no-plots --out \"$d/file\" 2>&1); test $? -eq 2 && echo \"$out\" | grep -q 'not a directory' && out=$(${_bin} run --no-plots --out \"$d/full\" 2>&1); test $? -eq 2 && echo \"$out\" | grep -q -e '--overwrite' && test -e \"$d/full/notes.txt\" && out=$(${_bin} run --no-plots --overwrite --out \"$d/taken\" 2>&1); test $? -eq 2 && echo \"$out\" | grep -q 'summary.json' && test -d \"$d/taken/summary.json\" && out=$(${_bin} run --no-plots --out \"$d/file/sub\" 2>&1); test $? -eq 2 && echo \"$out\" | grep -q -e '--out'")
# --overwrite removes a previous run's outputs (also a stale figure) and keeps other files; the
# printed summary says "not converged", never a -1 s or 1e9 placeholder
set(_ow ${_issue17}/overwrite)
add_test(NAME apps.cotrans_run_overwrite_replaces_previous_outputs
  COMMAND sh -c "rm -rf '${_ow}' && mkdir -p '${_ow}' && echo stale > '${_ow}/summary.json' && touch '${_ow}/errors_agent9.png' '${_ow}/notes.txt' && out=$(${_bin} run --duration 0.3 --no-plots --overwrite --out '${_ow}'); rc=$?; echo \"$out\"; test $rc -eq 1 && test ! -e '${_ow}/errors_agent9.png' && test -e '${_ow}/notes.txt' && grep -q '\"steps\": 3' '${_ow}/summary.json' && grep -q '\"interrupted\": false' '${_ow}/summary.json' && grep -q '\"time_to_converge_s\": null' '${_ow}/summary.json' && echo \"$out\" | grep -q 'not converged' && ! echo \"$out\" | grep -q -e '-1.0 s' -e '1000000000' -e '1e+09'")
set_tests_properties(apps.cotrans_run_overwrite_replaces_previous_outputs PROPERTIES
  FIXTURES_SETUP cotrans_issue17_run)
# render: malformed trajectory.csv rows exit 2 naming the file and the line
foreach(_case short long text nan)
  if(_case STREQUAL "short")
    set(_sed "3s/,[^,]*$//")
  elseif(_case STREQUAL "long")
    set(_sed "3s/$/,1/")
  elseif(_case STREQUAL "text")
    set(_sed "3s/^\\([^,]*\\),[^,]*/\\1,abc/")
  else()
    set(_sed "3s/^\\([^,]*\\),[^,]*/\\1,nan/")
  endif()
  add_test(NAME apps.cotrans_render_rejects_${_case}_row
    COMMAND sh -c "d='${_issue17}/render_${_case}'; rm -rf \"$d\" && mkdir -p \"$d\" && cp '${_ow}/scenario.yaml' '${_ow}/summary.json' \"$d\"/ && sed '${_sed}' '${_ow}/trajectory.csv' > \"$d/trajectory.csv\" && out=$(${_bin} render \"$d\" 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q 'trajectory.csv:3: '")
  set_tests_properties(apps.cotrans_render_rejects_${_case}_row PROPERTIES
    FIXTURES_REQUIRED cotrans_issue17_run LABELS unit)
endforeach()
add_test(NAME apps.cotrans_render_rejects_a_device_as_trajectory
  COMMAND sh -c "d='${_issue17}/render_dev'; rm -rf \"$d\" && mkdir -p \"$d\" && cp '${_ow}/scenario.yaml' \"$d\"/ && ln -s /dev/zero \"$d/trajectory.csv\" && out=$(${_bin} render \"$d\" 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q 'not a regular file'")
set_tests_properties(apps.cotrans_render_rejects_a_device_as_trajectory PROPERTIES
  FIXTURES_REQUIRED cotrans_issue17_run TIMEOUT 30)
# SIGINT / SIGTERM: a partial summary marked interrupted, exit 130 / 143
foreach(_sig INT TERM)
  add_test(NAME apps.cotrans_run_sig${_sig}_writes_interrupted_summary
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_interrupt.sh ${_bin} ${_issue17}/interrupt_${_sig} ${_sig})
  set_tests_properties(apps.cotrans_run_sig${_sig}_writes_interrupted_summary PROPERTIES
    TIMEOUT 120)
endforeach()
# the progress line (issue 21): on a pseudo-terminal (util-linux's script) with the time, the
# percentage, the ETA and the object's error; none with --quiet or with stderr a file
add_test(NAME apps.cotrans_run_progress_line_on_a_terminal_only
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_progress.sh ${_bin} ${_issue17}/progress)
set_tests_properties(apps.cotrans_run_progress_line_on_a_terminal_only PROPERTIES TIMEOUT 120)
cotrans_tier(closed_loop apps.cotrans_run_progress_line_on_a_terminal_only)
set_tests_properties(
  apps.cotrans_check_refuses_name_dotdot apps.cotrans_check_refuses_name_abs
  apps.cotrans_check_refuses_name_newline apps.cotrans_run_refuses_name_dotdot
  apps.cotrans_run_refuses_name_abs apps.cotrans_run_refuses_name_newline
  apps.cotrans_check_refuses_step_overflow apps.cotrans_check_refuses_special_files
  apps.cotrans_cli_values_checked apps.cotrans_run_out_checked_before_the_run
  apps.cotrans_run_overwrite_replaces_previous_outputs
  apps.cotrans_render_rejects_a_device_as_trajectory
  apps.cotrans_run_sigINT_writes_interrupted_summary
  apps.cotrans_run_sigTERM_writes_interrupted_summary
  PROPERTIES LABELS unit)
# cotrans view (issue 21): a short paper run, its HTML page, headless Chromium's screenshots at
# two times checked by pixels (not blank, the object moved, the obstacle drawn), and the checks
# failing where they must (a still object, a blank page); bad inputs exit 2 naming the file
set(_view ${CMAKE_CURRENT_BINARY_DIR}/view)
add_test(NAME apps.cotrans_view_run
  COMMAND sh -c "rm -rf '${_view}/run'; ${_bin} run --solver sqp-rti --duration 3 --no-plots --out '${_view}/run' --overwrite; rc=$?; test $rc -eq 0 -o $rc -eq 1 && test -s '${_view}/run/plans.csv' && head -n 1 '${_view}/run/plans.csv' | grep -qx 't,agent,node,pE_x,pE_y,pE_z,pO_x,pO_y,pO_z'")
set_tests_properties(apps.cotrans_view_run PROPERTIES FIXTURES_SETUP cotrans_view_run TIMEOUT 120)
add_test(NAME apps.cotrans_view_writes_one_html_file
  COMMAND sh -c "rm -f '${_view}/run/view.html' && ${_bin} view '${_view}/run' && test -s '${_view}/run/view.html' && grep -q 'data:text/javascript;base64,' '${_view}/run/view.html' && grep -q '\"frames\":' '${_view}/run/view.html' && grep -q '\"plans\":{' '${_view}/run/view.html' && ${_bin} view '${_view}/run' --out '${_view}/other.html' && cmp '${_view}/run/view.html' '${_view}/other.html'")
set_tests_properties(apps.cotrans_view_writes_one_html_file PROPERTIES
  FIXTURES_REQUIRED cotrans_view_run FIXTURES_SETUP cotrans_view_html TIMEOUT 60)
add_test(NAME apps.cotrans_view_screenshots_pass_the_pixel_checks
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/view_screenshots.sh ${_view}/run/view.html
          ${_view}/shots 0 3)
set_tests_properties(apps.cotrans_view_screenshots_pass_the_pixel_checks PROPERTIES
  FIXTURES_REQUIRED cotrans_view_html FIXTURES_SETUP cotrans_view_shots TIMEOUT 300)
add_test(NAME apps.cotrans_view_pixel_check_fails_on_a_still_object
  COMMAND sh -c "out=$(/usr/bin/python3 '${CMAKE_CURRENT_SOURCE_DIR}/view_pixels.py' '${_view}/shots/early.png' '${_view}/shots/early.png'); rc=$?; echo \"$out\"; test $rc -eq 1 && echo \"$out\" | grep -q 'FAIL: the object did not move'")
set_tests_properties(apps.cotrans_view_pixel_check_fails_on_a_still_object PROPERTIES
  FIXTURES_REQUIRED cotrans_view_shots TIMEOUT 60)
add_test(NAME apps.cotrans_view_pixel_check_fails_on_a_blank_page
  COMMAND sh -c "mkdir -p '${_view}/blank' && printf '<html><body style=\"background:#f3f5f8\"></body></html>' > '${_view}/blank/view.html' && out=$(VIEW_DOM_CHECK=0 sh '${CMAKE_CURRENT_SOURCE_DIR}/view_screenshots.sh' '${_view}/blank/view.html' '${_view}/blank' 0 3); rc=$?; echo \"$out\"; test $rc -eq 1 && echo \"$out\" | grep -q 'FAIL: .*early.png: blank' && echo \"$out\" | grep -q 'FAIL: .*no obstacle drawn'")
set_tests_properties(apps.cotrans_view_pixel_check_fails_on_a_blank_page PROPERTIES TIMEOUT 300)
cotrans_tier(closed_loop apps.cotrans_view_run apps.cotrans_view_writes_one_html_file
  apps.cotrans_view_screenshots_pass_the_pixel_checks
  apps.cotrans_view_pixel_check_fails_on_a_still_object
  apps.cotrans_view_pixel_check_fails_on_a_blank_page)
# bad inputs, on the unit tier's short run (${_ow}): each exits 2 naming the file (and line)
add_test(NAME apps.cotrans_view_rejects_a_missing_directory
  COMMAND sh -c "out=$(${_bin} view '${_view}/no/such/run' 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q \"view: '${_view}/no/such/run' is not a run directory\"")
# each case: the file, the sed edit of the short run's copy, a piece of the message
# (separate variables: a CMake list would not split inside the edits' [ ])
set(_vf_trajectory_short trajectory.csv)
set(_vs_trajectory_short "3s/,[^,]*$//")
set(_vm_trajectory_short "trajectory.csv:3: ")
set(_vf_trajectory_text trajectory.csv)
set(_vs_trajectory_text "3s/^\\([^,]*\\),[^,]*/\\1,abc/")
set(_vm_trajectory_text "trajectory.csv:3: column")
set(_vf_trajectory_header trajectory.csv)
set(_vs_trajectory_header "1s/,q1_1,/,qq,/")
set(_vm_trajectory_header "trajectory.csv:1: no column 'q1_1'")
set(_vf_plans_agent plans.csv)
set(_vs_plans_agent "3s/^\\([^,]*\\),[^,]*/\\1,9/")
set(_vm_plans_agent "plans.csv:3: column 'agent'")
set(_vf_plans_nan plans.csv)
set(_vs_plans_nan "4s/,[^,]*$/,nan/")
set(_vm_plans_nan "plans.csv:4: column 'pO_z'")
set(_vf_summary_json summary.json)
set(_vs_summary_json "1s/{/[/")
set(_vm_summary_json "summary.json: not JSON")
foreach(_name trajectory_short trajectory_text trajectory_header plans_agent plans_nan
        summary_json)
  set(_file ${_vf_${_name}})
  set(_sed "${_vs_${_name}}")
  set(_msg "${_vm_${_name}}")
  add_test(NAME apps.cotrans_view_rejects_bad_${_name}
    COMMAND sh -c "d='${_view}/bad_${_name}'; rm -rf \"$d\" && mkdir -p \"$d\" && cp '${_ow}/scenario.yaml' '${_ow}/summary.json' '${_ow}/trajectory.csv' '${_ow}/plans.csv' \"$d\"/ && sed '${_sed}' '${_ow}/${_file}' > \"$d/${_file}\" && out=$(${_bin} view \"$d\" 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -qF \"${_file}\" && echo \"$out\" | grep -qF \"${_msg}\" && test ! -e \"$d/view.html\"")
  set_tests_properties(apps.cotrans_view_rejects_bad_${_name} PROPERTIES
    FIXTURES_REQUIRED cotrans_issue17_run TIMEOUT 30)
  list(APPEND _view_bad apps.cotrans_view_rejects_bad_${_name})
endforeach()
add_test(NAME apps.cotrans_view_rejects_a_missing_summary
  COMMAND sh -c "d='${_view}/no_summary'; rm -rf \"$d\" && mkdir -p \"$d\" && cp '${_ow}/scenario.yaml' '${_ow}/trajectory.csv' \"$d\"/ && out=$(${_bin} view \"$d\" 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q 'summary.json'")
set_tests_properties(apps.cotrans_view_rejects_a_missing_summary PROPERTIES
  FIXTURES_REQUIRED cotrans_issue17_run TIMEOUT 30)
cotrans_tier(unit apps.cotrans_view_rejects_a_missing_directory
  apps.cotrans_view_rejects_a_missing_summary ${_view_bad})

# cotrans render --renderer mujoco (issue 21): MuJoCo's renderer offscreen (OSMesa) on a short
# paper run; the first and the last key frame checked by pixels (not blank, the obstacle, the
# object and agent 1 drawn, the object moved), the check failing on a blank frame, and the
# matplotlib renderer still there on request
set(_mjr ${CMAKE_CURRENT_BINARY_DIR}/render_mujoco)
add_test(NAME apps.cotrans_render_mujoco_run
  COMMAND sh -c "rm -rf '${_mjr}/run'; ${_bin} run --solver sqp-rti --duration 3 --no-plots --quiet --out '${_mjr}/run'; rc=$?; test $rc -eq 0 -o $rc -eq 1")
set_tests_properties(apps.cotrans_render_mujoco_run PROPERTIES FIXTURES_SETUP cotrans_render_mujoco_run TIMEOUT 120)
add_test(NAME apps.cotrans_render_mujoco_draws_the_bodies
  COMMAND sh -c "d='${_mjr}/run'; rm -rf \"$d/render\"; out=$(${_bin} render \"$d\" 2>&1); rc=$?; echo \"$out\"; test $rc -eq 0 && ! echo \"$out\" | grep -q 'not available' && test ! -e \"$d/render_frames.csv\" && test -s \"$d/render/run.mp4\" && test -s \"$d/render/run.gif\" && test ! -e \"$d/render/frames\" && /usr/bin/python3 '${CMAKE_CURRENT_SOURCE_DIR}/render_pixels.py' \"$d/render/keyframe_0.png\" \"$d/render/keyframe_4.png\"")
set_tests_properties(apps.cotrans_render_mujoco_draws_the_bodies PROPERTIES
  FIXTURES_REQUIRED cotrans_render_mujoco_run FIXTURES_SETUP cotrans_render_mujoco_frames TIMEOUT 300)
add_test(NAME apps.cotrans_render_pixel_check_fails_on_a_blank_frame
  COMMAND sh -c "mkdir -p '${_mjr}' && /usr/bin/python3 -c \"import struct,zlib;w,h=80,60;c=lambda k,b:struct.pack('>I',len(b))+k+b+struct.pack('>I',zlib.crc32(k+b));open('${_mjr}/blank.png','wb').write(b'\\x89PNG\\r\\n\\x1a\\n'+c(b'IHDR',struct.pack('>IIBBBBB',w,h,8,2,0,0,0))+c(b'IDAT',zlib.compress(b''.join(b'\\x00'+b'\\x40'*3*w for _ in range(h))))+c(b'IEND',b''))\" && out=$(/usr/bin/python3 '${CMAKE_CURRENT_SOURCE_DIR}/render_pixels.py' '${_mjr}/blank.png' '${_mjr}/run/render/keyframe_4.png'); rc=$?; echo \"$out\"; test $rc -eq 1 && echo \"$out\" | grep -q 'FAIL: .*blank.png: blank' && echo \"$out\" | grep -q 'FAIL: .*blank.png: no obstacle drawn' && ! echo \"$out\" | grep -q 'FAIL: .*keyframe_4.png'")
set_tests_properties(apps.cotrans_render_pixel_check_fails_on_a_blank_frame PROPERTIES
  FIXTURES_REQUIRED cotrans_render_mujoco_frames TIMEOUT 120)
add_test(NAME apps.cotrans_render_matplotlib_on_request
  COMMAND sh -c "d='${_mjr}/mpl'; rm -rf \"$d\" && mkdir -p \"$d\" && cp '${_mjr}/run/scenario.yaml' '${_mjr}/run/summary.json' '${_mjr}/run/trajectory.csv' \"$d\"/ && ${_bin} render \"$d\" --renderer matplotlib && test -s \"$d/render_frames.csv\" && test -s \"$d/render/keyframe_0.png\" && test -s \"$d/render/run.mp4\"")
set_tests_properties(apps.cotrans_render_matplotlib_on_request PROPERTIES
  FIXTURES_REQUIRED cotrans_render_mujoco_run TIMEOUT 600)
add_test(NAME apps.cotrans_render_unknown_renderer_exits_2
  COMMAND sh -c "${_bin} render . --renderer povray; test $? -eq 2")
cotrans_tier(closed_loop apps.cotrans_render_mujoco_run apps.cotrans_render_mujoco_draws_the_bodies
  apps.cotrans_render_pixel_check_fails_on_a_blank_frame apps.cotrans_render_matplotlib_on_request)
add_test(NAME apps.cotrans_run_renderer_without_video_exits_2
  COMMAND sh -c "out=$(${_bin} run --renderer matplotlib --duration 1 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q -- '--renderer: needs --video'")
add_test(NAME apps.cotrans_run_quiet_over_dds_exits_2
  COMMAND sh -c "out=$(${_bin} run --transport dds --quiet --duration 1 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q -- '--quiet: not available with --transport dds'")
cotrans_tier(unit apps.cotrans_render_unknown_renderer_exits_2
  apps.cotrans_run_renderer_without_video_exits_2 apps.cotrans_run_quiet_over_dds_exits_2)

# Issue 6: the team as processes on DDS. Each test its own DDS domain (20..40), so tests that
# run in parallel do not cross; sqp-rti keeps the runs short.

if(COTRANS_WITH_DDS)
  set(_dds_common --transport dds --solver sqp-rti --no-plots)
  # deterministic (lock-step) DDS run of the paper scenario = the in-process sqp-rti run
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_lockstep)
  add_test(NAME apps.dds_lockstep_run
    COMMAND cotrans_cli run ${_dds_common} --lockstep --domain 21 --out ${_dir} --overwrite)
  set_tests_properties(apps.dds_lockstep_run PROPERTIES TIMEOUT 600
    FIXTURES_SETUP cotrans_dds_lockstep)
  add_test(NAME apps.dds_lockstep_equals_in_process
    COMMAND ${CMAKE_COMMAND} -DREFERENCE=${CMAKE_CURRENT_BINARY_DIR}/paper_sqp-rti/summary.json
            -DCANDIDATE=${_dir}/summary.json
            "-DPATHS=closed_loop_cost.total;closed_loop_cost.tracking;closed_loop_cost.input;time_to_converge_s;final_error.position_m;final_error.orientation_rad;final_error.velocity;x_O_final.0;x_O_final.1;x_O_final.2;min_obstacle_clearance_m;min_inter_agent_clearance_m;min_obstacle_separation;min_agent_separation;min_singularity_margin;min_arm_speed_margin;max_abs_input;max_obstacle_function;max_grasp_inconsistency;fallbacks;agents.1.max_tracking_residual;agents.2.max_tracking_residual;steps"
            -DREL_TOL=1e-9 -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_summaries.cmake)
  set_tests_properties(apps.dds_lockstep_equals_in_process PROPERTIES
    FIXTURES_REQUIRED "cotrans_dds_lockstep;cotrans_paper_sqp-rti")

  # real time with 20% of the predictions dropped and every one delayed by 30 ms
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_drop_delay)
  add_test(NAME apps.dds_drop20_delay30_run
    COMMAND cotrans_cli run ${_dds_common} --duration 25 --domain 22 --drop 0.2 --delay-ms 30 --speed-margin 0.06
            --seed 6 --out ${_dir} --overwrite)
  set_tests_properties(apps.dds_drop20_delay30_run PROPERTIES TIMEOUT 600
    FIXTURES_SETUP cotrans_dds_drop_delay)
  add_test(NAME apps.dds_drop20_delay30_acceptance
    COMMAND ${CMAKE_COMMAND} -DSUMMARY=${_dir}/summary.json
            -DEXPECT=${PROJECT_SOURCE_DIR}/tests/golden/acceptance.json
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
  add_test(NAME apps.dds_drop20_delay30_faults_counted
    COMMAND ${CMAKE_COMMAND} -DSUMMARY=${_dir}/summary.json
            -DEXPECT=${PROJECT_SOURCE_DIR}/tests/golden/dds_faults.json
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
  set_tests_properties(apps.dds_drop20_delay30_acceptance apps.dds_drop20_delay30_faults_counted
    PROPERTIES FIXTURES_REQUIRED cotrans_dds_drop_delay)

  # real time with 20% of the predictions duplicated, 20% reordered, every one delayed by 10 ms
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_duplicate_reorder)
  add_test(NAME apps.dds_duplicate_reorder_run
    COMMAND cotrans_cli run ${_dds_common} --duration 25 --domain 28 --duplicate 0.2 --reorder 0.2
            --delay-ms 10 --seed 7 --speed-margin 0.06 --out ${_dir} --overwrite)
  set_tests_properties(apps.dds_duplicate_reorder_run PROPERTIES TIMEOUT 600
    FIXTURES_SETUP cotrans_dds_duplicate_reorder)
  add_test(NAME apps.dds_duplicate_reorder_acceptance
    COMMAND ${CMAKE_COMMAND} -DSUMMARY=${_dir}/summary.json
            -DEXPECT=${PROJECT_SOURCE_DIR}/tests/golden/acceptance.json
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
  add_test(NAME apps.dds_duplicate_reorder_faults_counted
    COMMAND ${CMAKE_COMMAND} -DSUMMARY=${_dir}/summary.json
            -DEXPECT=${PROJECT_SOURCE_DIR}/tests/golden/dds_duplicate_reorder.json
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
  set_tests_properties(apps.dds_duplicate_reorder_acceptance apps.dds_duplicate_reorder_faults_counted
    PROPERTIES FIXTURES_REQUIRED cotrans_dds_duplicate_reorder)

  # a follower killed (SIGKILL) mid-run and restarted 3 s later: the team holds, resumes, and
  # reaches the goal
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_kill_restart)
  add_test(NAME apps.dds_follower_killed_and_restarted_run
    COMMAND cotrans_cli run ${_dds_common} --duration 40 --domain 23 --delay-ms 30 --speed-margin 0.06
            --kill-agent 3 --kill-after 5 --restart-after 3 --out ${_dir} --overwrite)
  set_tests_properties(apps.dds_follower_killed_and_restarted_run PROPERTIES TIMEOUT 600
    FIXTURES_SETUP cotrans_dds_kill_restart)
  cotrans_summary_checks(cotrans_dds_kill_restart ${_dir}/summary.json
    apps.dds_follower_killed_and_restarted_acceptance=acceptance.json
    apps.dds_follower_killed_and_restarted_held=dds_kill_restart.json)

  # killed for good: the team stops safely, the run reports it and exits 3
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_kill)
  add_test(NAME apps.dds_follower_killed_for_good_exits_3
    COMMAND sh -c "$<TARGET_FILE:cotrans_cli> run --transport dds --solver sqp-rti --no-plots --duration 20 --domain 24 --delay-ms 30 --speed-margin 0.06 --kill-agent 3 --kill-after 5 --out '${_dir}' --overwrite; test $? -eq 3")
  set_tests_properties(apps.dds_follower_killed_for_good_exits_3 PROPERTIES TIMEOUT 600
    FIXTURES_SETUP cotrans_dds_kill)
  cotrans_summary_checks(cotrans_dds_kill ${_dir}/summary.json apps.dds_follower_killed_for_good_stops_safely=dds_safe_stop.json)

  # two hosts: network namespaces joined by a veth pair (needs root, as in CI)
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_two_hosts)
  add_test(NAME apps.dds_two_hosts_run
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/dds_two_hosts.sh $<TARGET_FILE:cotrans_cli> ${_dir} 25)
  set_tests_properties(apps.dds_two_hosts_run PROPERTIES TIMEOUT 600
    FIXTURES_SETUP cotrans_dds_two_hosts)
  cotrans_summary_checks(cotrans_dds_two_hosts ${_dir}/summary.json apps.dds_two_hosts_acceptance=acceptance.json)

  # Ctrl-C: clean shutdown, no orphan process, no shared-memory file
  add_test(NAME apps.dds_interrupt_shuts_the_team_down
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/dds_interrupt.sh $<TARGET_FILE:cotrans_cli>
            ${CMAKE_CURRENT_BINARY_DIR}/dds_interrupt 26)
  set_tests_properties(apps.dds_interrupt_shuts_the_team_down PROPERTIES TIMEOUT 120)

  # bad input exits 2
  add_test(NAME apps.dds_lockstep_with_drop_exits_2
    COMMAND sh -c "$<TARGET_FILE:cotrans_cli> run --transport dds --lockstep --drop 0.1 --domain 27; test $? -eq 2")
  # options of the in-process run refused with --transport dds, before any process starts
  add_test(NAME apps.dds_cli_values_checked
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_values.sh $<TARGET_FILE:cotrans_cli>
            ${CMAKE_CURRENT_BINARY_DIR}/issue17/cli_values_dds ${CMAKE_CURRENT_BINARY_DIR}/issue17/dt_half.yaml dds)
  set_tests_properties(apps.dds_cli_values_checked PROPERTIES LABELS unit)
  add_test(NAME apps.dds_agent_bad_id_exits_2
    COMMAND sh -c "$<TARGET_FILE:cotrans_cli> agent --id 5 --domain 27; test $? -eq 2")
  # the stall and the pace (issue 16): lock-step waits for every message, a slowed stall needs
  # the paced plant; both refused before any process starts
  add_test(NAME apps.dds_lockstep_with_stall_exits_2
    COMMAND sh -c "out=$($<TARGET_FILE:cotrans_cli> run --transport dds --lockstep --stall-agent 1 --stall-for 1 --domain 27 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q 'stall-agent'")
  add_test(NAME apps.dds_stall_factor_without_pace_exits_2
    COMMAND sh -c "out=$($<TARGET_FILE:cotrans_cli> run --transport dds --stall-agent 1 --stall-for 1 --stall-factor 3 --domain 27 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q 'needs --pace'")

  # issue 16: the leader's computation stalls for 1 s from t = 2 s (its inputs late, nothing
  # sent) in a paced run (simulated time at wall-clock speed, the plant takes what arrived by
  # each deadline): the plant runs the leader's robot on its kept plan, then brakes it; the
  # followers hold; the team resumes and reaches the goal with every constraint held
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_paced_stall)
  add_test(NAME apps.dds_paced_stalled_leader_run
    COMMAND cotrans_cli run ${_dds_common} --duration 20 --domain 29 --pace 1 --speed-margin 0.06
            --stall-agent 1 --stall-at 2 --stall-for 1 --out ${_dir} --overwrite)
  set_tests_properties(apps.dds_paced_stalled_leader_run PROPERTIES TIMEOUT 300
    FIXTURES_SETUP cotrans_dds_paced_stall)
  cotrans_summary_checks(cotrans_dds_paced_stall ${_dir}/summary.json
    apps.dds_paced_stalled_leader_acceptance=acceptance.json
    apps.dds_paced_stalled_leader_kept_plan=dds_paced_stall.json)
  # failover on and 30% of the predictions dropped, in real time: nobody is taken for dead (death
  # is a lost liveliness only; the age rule it replaced made 4 and 9 false failovers here, seeds 1
  # and 2), every constraint held
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_failover_drop30)
  # (exit 0 or 1: the team need not reach the goal in 20 s with these losses; never 4)
  add_test(NAME apps.dds_failover_drop30_no_false_death_run
    COMMAND sh -c "$<TARGET_FILE:cotrans_cli> run --transport dds --solver sqp-rti --no-plots --duration 20 --domain 25 --speed-margin 0.06 --failover --drop 0.3 --seed 1 --out '${_dir}' --overwrite; rc=$?; echo \"exit $rc\"; test $rc -le 1")
  set_tests_properties(apps.dds_failover_drop30_no_false_death_run PROPERTIES TIMEOUT 300
    FIXTURES_SETUP cotrans_dds_failover_drop30)
  cotrans_summary_checks(cotrans_dds_failover_drop30 ${_dir}/summary.json
    apps.dds_failover_drop30_no_false_death_held=dds_failover_no_false_death.json)

  # real time (not paced), the leader stalled for 2 s from t = 1 s, as the team heads for the
  # obstacle at 1.2 m/s: its last plan ends where the team cannot be braked short of the
  # obstacle, so the plant refuses it and stops the team at once (BrakeCheck; before it, the
  # object entered the obstacle, clearance -0.067 m in process)
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_stall_near_obstacle)
  add_test(NAME apps.dds_stalled_leader_near_obstacle_run
    COMMAND cotrans_cli run ${_dds_common} --duration 20 --domain 40 --speed-margin 0.06
            --stall-agent 1 --stall-at 1 --stall-for 2 --out ${_dir} --overwrite)
  set_tests_properties(apps.dds_stalled_leader_near_obstacle_run PROPERTIES TIMEOUT 300
    FIXTURES_SETUP cotrans_dds_stall_near_obstacle)
  cotrans_summary_checks(cotrans_dds_stall_near_obstacle ${_dir}/summary.json
    apps.dds_stalled_leader_near_obstacle_acceptance=acceptance.json
    apps.dds_stalled_leader_near_obstacle_refused=dds_stall_near_obstacle.json)

  # real time (not paced), the lowest-priority follower stalled for 1 s from t = 2 s: nobody
  # reads its predictions, the plant's state says its robot was stopped, so the team holds; the
  # plant does not wait for the stalled input
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_stalled_follower)
  add_test(NAME apps.dds_stalled_follower_run
    COMMAND cotrans_cli run ${_dds_common} --duration 20 --domain 32 --speed-margin 0.06
            --stall-agent 3 --stall-at 2 --stall-for 1 --out ${_dir} --overwrite)
  set_tests_properties(apps.dds_stalled_follower_run PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE
    FIXTURES_SETUP cotrans_dds_stalled_follower)
  add_test(NAME apps.dds_stalled_follower_acceptance
    COMMAND ${CMAKE_COMMAND} -DSUMMARY=${_dir}/summary.json
            -DEXPECT=${PROJECT_SOURCE_DIR}/tests/golden/acceptance.json
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
  add_test(NAME apps.dds_stalled_follower_held
    COMMAND ${CMAKE_COMMAND} -DSUMMARY=${_dir}/summary.json
            -DEXPECT=${PROJECT_SOURCE_DIR}/tests/golden/dds_stalled_follower.json
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
  set_tests_properties(apps.dds_stalled_follower_acceptance apps.dds_stalled_follower_held
    PROPERTIES FIXTURES_REQUIRED cotrans_dds_stalled_follower)
  # the same stall as slowed solves (each 1000 times longer, ending with the stall): the
  # leader's inputs miss the paced plant's deadlines for real and arrive late
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_paced_slowed)
  add_test(NAME apps.dds_paced_slowed_leader_run
    COMMAND cotrans_cli run ${_dds_common} --duration 20 --domain 30 --pace 1 --speed-margin 0.06
            --stall-agent 1 --stall-at 2 --stall-for 1 --stall-factor 1000 --out ${_dir} --overwrite)
  set_tests_properties(apps.dds_paced_slowed_leader_run PROPERTIES TIMEOUT 300
    FIXTURES_SETUP cotrans_dds_paced_slowed)
  cotrans_summary_checks(cotrans_dds_paced_slowed ${_dir}/summary.json
    apps.dds_paced_slowed_leader_acceptance=acceptance.json
    apps.dds_paced_slowed_leader_missed_deadlines=dds_paced_slowed.json)
  # paced, the kill fault's times are simulated: agent 3 killed at t = 5 s, restarted at 8 s
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_paced_kill_restart)
  add_test(NAME apps.dds_paced_follower_killed_and_restarted_run
    COMMAND cotrans_cli run ${_dds_common} --duration 20 --domain 31 --pace 1 --speed-margin 0.06
            --kill-agent 3 --kill-after 5 --restart-after 3 --out ${_dir} --overwrite)
  set_tests_properties(apps.dds_paced_follower_killed_and_restarted_run PROPERTIES TIMEOUT 300
    FIXTURES_SETUP cotrans_dds_paced_kill_restart)
  cotrans_summary_checks(cotrans_dds_paced_kill_restart ${_dir}/summary.json
    apps.dds_paced_follower_killed_and_restarted_acceptance=acceptance.json
    apps.dds_paced_follower_killed_and_restarted_kept_plan=dds_paced_kill_restart.json)

  # issue 17: forged samples from an independent participant (tests/comm/forge_samples.cpp)
  # while a real-time team runs: the team finishes normally, every forgery dropped and counted
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_forged)
  add_test(NAME apps.dds_forged_samples_run
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/dds_forged.sh $<TARGET_FILE:cotrans_cli>
            $<TARGET_FILE:forge_samples> ${_dir} 42)
  set_tests_properties(apps.dds_forged_samples_run PROPERTIES TIMEOUT 600
    LABELS realtime_dds RUN_SERIAL TRUE FIXTURES_SETUP cotrans_dds_forged)
  add_test(NAME apps.dds_forged_samples_acceptance
    COMMAND ${CMAKE_COMMAND} -DSUMMARY=${_dir}/summary.json
            -DEXPECT=${PROJECT_SOURCE_DIR}/tests/golden/acceptance.json
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
  add_test(NAME apps.dds_forged_samples_counted
    COMMAND ${CMAKE_COMMAND} -DSUMMARY=${_dir}/summary.json
            -DEXPECT=${PROJECT_SOURCE_DIR}/tests/golden/dds_forged.json
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
  set_tests_properties(apps.dds_forged_samples_acceptance apps.dds_forged_samples_counted
    PROPERTIES LABELS realtime_dds FIXTURES_REQUIRED cotrans_dds_forged)
  # one scenario for the team: processes on different scenarios refuse each other, exit 2
  add_test(NAME apps.dds_scenario_mismatch_refused
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/dds_mismatch.sh $<TARGET_FILE:cotrans_cli>
            ${CMAKE_CURRENT_BINARY_DIR}/dds_mismatch 43)
  set_tests_properties(apps.dds_scenario_mismatch_refused PROPERTIES TIMEOUT 300
    LABELS realtime_dds RUN_SERIAL TRUE)

  # Issue 21: ROS 2 out of the box (docs/transport.md), domains 49-51: a stand-in for a stock
  # ROS 2 node (tests/ros2/ros2_node.c) with the shipped configuration sees every topic of a
  # --ros2 team and sends it goals, on this host and in a loopback-only network namespace; a
  # team without --ros2 it does not see
  set(_ros2 sh ${CMAKE_CURRENT_SOURCE_DIR}/dds_ros2.sh)
  set(_ros2_args $<TARGET_FILE:cotrans_cli> $<TARGET_FILE:ros2_node>
      ${PROJECT_SOURCE_DIR}/config/cyclonedds-ros2.xml)
  add_test(NAME apps.dds_ros2_node_sees_the_team_and_sends_goals
    COMMAND ${_ros2} goals ${_ros2_args} ${CMAKE_CURRENT_BINARY_DIR}/dds_ros2_goals 49)
  add_test(NAME apps.dds_ros2_node_sees_nothing_without_the_switch
    COMMAND ${_ros2} plain ${_ros2_args} ${CMAKE_CURRENT_BINARY_DIR}/dds_ros2_plain 50)
  add_test(NAME apps.dds_ros2_loopback_only_namespace
    COMMAND ${_ros2} loopback ${_ros2_args} ${CMAKE_CURRENT_BINARY_DIR}/dds_ros2_loopback 51)
  add_test(NAME apps.dds_ros2_failover_successor_keeps_the_goal
    COMMAND ${_ros2} failover ${_ros2_args} ${CMAKE_CURRENT_BINARY_DIR}/dds_ros2_failover 54)
  set_tests_properties(apps.dds_ros2_node_sees_the_team_and_sends_goals
    apps.dds_ros2_node_sees_nothing_without_the_switch apps.dds_ros2_loopback_only_namespace
    apps.dds_ros2_failover_successor_keeps_the_goal
    PROPERTIES TIMEOUT 300 LABELS realtime_dds RUN_SERIAL TRUE)
  # --ros2 is refused where it means nothing or conflicts: exit 2
  add_test(NAME apps.dds_ros2_refused_in_process
    COMMAND sh -c "$<TARGET_FILE:cotrans_cli> run --ros2 --duration 0.1; test $? -eq 2")
  add_test(NAME apps.dds_ros2_refused_with_interface_or_peer
    COMMAND sh -c "$<TARGET_FILE:cotrans_cli> run --transport dds --ros2 --interface lo --domain 49; test $? -eq 2 && $<TARGET_FILE:cotrans_cli> plant --ros2 --peer 127.0.0.1 --domain 49; test $? -eq 2 && $<TARGET_FILE:cotrans_cli> agent --id 1 --ros2 --interface lo --domain 49; test $? -eq 2")
  cotrans_tier(unit apps.dds_ros2_refused_in_process apps.dds_ros2_refused_with_interface_or_peer)

  # Issue 17: DDS Security (docs/transport.md, "Secure mode"), domains 71-74. The team's
  # keystore and a foreign one (another CA, another organization), both made by the script.
  set(_ks ${CMAKE_CURRENT_BINARY_DIR}/dds_security_keystores)
  # the paper team's MeasuredState sizes (3 agents, n_i = 4: x 2 x 12, u 12), for the forged state
  set(COTRANS_TEAM_NX 24)
  set(COTRANS_TEAM_NU 12)
  set(_mk "bash ${PROJECT_SOURCE_DIR}/scripts/make-dds-security.sh")
  add_test(NAME apps.dds_security_keystores
    COMMAND sh -c "rm -rf '${_ks}' && ${_mk} '${_ks}/team' && ${_mk} --org intruders '${_ks}/foreign' && ${_mk} --org intruders2 '${_ks}/foreign2' && openssl smime -verify -text -in '${_ks}/team/enclaves/cotrans/agent_2/permissions.p7s' -CAfile '${_ks}/team/public/permissions_ca.cert.pem' | grep -q 'CN=agent_2,O=cotrans' && openssl verify -CAfile '${_ks}/team/public/identity_ca.cert.pem' '${_ks}/team/enclaves/cotrans/plant/cert.pem' && ! openssl verify -CAfile '${_ks}/team/public/identity_ca.cert.pem' '${_ks}/foreign/enclaves/cotrans/plant/cert.pem'")
  # (the keystore is a fixture of the real-time tests: it takes their tier, as ctest pulls a
  # fixture's setup into any selection of a test that requires it)
  set_tests_properties(apps.dds_security_keystores PROPERTIES LABELS realtime_dds
    FIXTURES_SETUP cotrans_dds_keystores)
  # the same 3 s lock-step run, plain (the reference) and secure with three intruders
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_security_plain)
  add_test(NAME apps.dds_security_plain_reference_run
    COMMAND sh -c "$<TARGET_FILE:cotrans_cli> run --transport dds --solver sqp-rti --no-plots --lockstep --duration 3 --timeout 8 --domain 71 --overwrite --out '${_dir}'; test $? -eq 1")
  set(_intruder sh ${CMAKE_CURRENT_SOURCE_DIR}/dds_security.sh)
  add_test(NAME apps.dds_security_secure_run_with_intruders
    COMMAND ${_intruder} secure $<TARGET_FILE:cotrans_cli> $<TARGET_FILE:dds_intruder>
            ${CMAKE_CURRENT_BINARY_DIR}/dds_security_secure 72 ${_ks}/team ${_ks}/foreign
            ${_ks}/foreign2 ${COTRANS_TEAM_NX} ${COTRANS_TEAM_NU})
  add_test(NAME apps.dds_security_equals_plain
    COMMAND ${CMAKE_COMMAND} -DREFERENCE=${_dir}/summary.json
            -DCANDIDATE=${CMAKE_CURRENT_BINARY_DIR}/dds_security_secure/run/summary.json
            "-DPATHS=closed_loop_cost.total;closed_loop_cost.tracking;closed_loop_cost.input;final_error.position_m;final_error.orientation_rad;final_error.velocity;x_O_final.0;x_O_final.1;x_O_final.2;min_obstacle_clearance_m;min_inter_agent_clearance_m;min_singularity_margin;min_arm_speed_margin;max_abs_input;max_grasp_inconsistency;fallbacks;steps"
            -DREL_TOL=0 -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_summaries.cmake)
  # the control: without security the intruder's forged state reaches the agents and the team
  # fails, so the secure run's normal end is the security's doing
  add_test(NAME apps.dds_security_plain_team_falls_to_the_intruder
    COMMAND ${_intruder} plain $<TARGET_FILE:cotrans_cli> $<TARGET_FILE:dds_intruder>
            ${CMAKE_CURRENT_BINARY_DIR}/dds_security_plain_intruder 73
            ${COTRANS_TEAM_NX} ${COTRANS_TEAM_NU})
  # a plant with a certificate of another CA (and its key) is refused when it starts: exit 2
  set(_bad ${CMAKE_CURRENT_BINARY_DIR}/dds_security_bad)
  add_test(NAME apps.dds_security_foreign_certificate_exits_2
    COMMAND sh -c "rm -rf '${_bad}' && cp -r '${_ks}/team' '${_bad}' && cp '${_ks}/foreign/enclaves/cotrans/plant/cert.pem' '${_ks}/foreign/enclaves/cotrans/plant/key.pem' '${_bad}/enclaves/cotrans/plant/' && out=$($<TARGET_FILE:cotrans_cli> plant --security '${_bad}' --domain 74 --duration 1 --timeout 2 --no-plots --out '${_bad}/out' 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q 'refused enclave .*cotrans/plant'")
  # a missing file of one enclave: exit 2 naming it, before any process starts
  set(_miss ${CMAKE_CURRENT_BINARY_DIR}/dds_security_missing)
  add_test(NAME apps.dds_security_missing_file_exits_2
    COMMAND sh -c "rm -rf '${_miss}' && cp -r '${_ks}/team' '${_miss}' && rm '${_miss}/enclaves/cotrans/agent_2/permissions.p7s' && out=$($<TARGET_FILE:cotrans_cli> run --transport dds --security '${_miss}' --domain 74 --duration 1 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q 'agent_2/permissions.p7s: no such file'")
  set_tests_properties(apps.dds_security_missing_file_exits_2 PROPERTIES LABELS realtime_dds
    FIXTURES_REQUIRED cotrans_dds_keystores)
  set_tests_properties(apps.dds_security_plain_reference_run PROPERTIES TIMEOUT 300
    FIXTURES_SETUP cotrans_dds_security_plain)
  set_tests_properties(apps.dds_security_secure_run_with_intruders PROPERTIES TIMEOUT 300
    FIXTURES_REQUIRED cotrans_dds_keystores FIXTURES_SETUP cotrans_dds_security_secure)
  set_tests_properties(apps.dds_security_equals_plain PROPERTIES
    FIXTURES_REQUIRED "cotrans_dds_security_plain;cotrans_dds_security_secure")
  set_tests_properties(apps.dds_security_plain_team_falls_to_the_intruder PROPERTIES TIMEOUT 300)
  set_tests_properties(apps.dds_security_foreign_certificate_exits_2 PROPERTIES TIMEOUT 120
    FIXTURES_REQUIRED cotrans_dds_keystores)
  # issue 21 with DDS Security (domain 53): a --ros2 secure team, the ROS 2 stand-in in the
  # team's monitor enclave (SROS2's environment) reads every topic and its goals reach the plant
  add_test(NAME apps.dds_ros2_secure_monitor_sends_goals
    COMMAND ${_ros2} secure ${_ros2_args} ${CMAKE_CURRENT_BINARY_DIR}/dds_ros2_secure 53 ${_ks}/team)
  set_tests_properties(apps.dds_ros2_secure_monitor_sends_goals PROPERTIES TIMEOUT 300
    LABELS realtime_dds RUN_SERIAL TRUE FIXTURES_REQUIRED cotrans_dds_keystores)
  set_tests_properties(apps.dds_security_plain_reference_run
    apps.dds_security_secure_run_with_intruders apps.dds_security_equals_plain
    apps.dds_security_plain_team_falls_to_the_intruder apps.dds_security_foreign_certificate_exits_2
    PROPERTIES LABELS realtime_dds RUN_SERIAL TRUE)

  # issue 16, leader failover over DDS: the leader kills itself (SIGKILL) at the first state of
  # t >= 5 s of simulated time; the followers see its prediction writer lose its liveliness,
  # agent 2 takes the leader's FHOCP over at 5.1 s (epoch 1: 2>3, passive 1), the plant makes
  # robot 1 passive on the new epoch. Lock-step (deterministic): the run equals the in-process
  # run of the same kill (apps.cotrans_run_killed_leader) in every field
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_killed_leader)
  add_test(NAME apps.dds_killed_leader_lockstep_run
    COMMAND cotrans_cli run ${_dds_common} --lockstep --domain 33 --kill-agent 1 --kill-at 5
            --out ${_dir} --overwrite)
  set_tests_properties(apps.dds_killed_leader_lockstep_run PROPERTIES TIMEOUT 600
    FIXTURES_SETUP cotrans_dds_killed_leader)
  cotrans_summary_checks(cotrans_dds_killed_leader ${_dir}/summary.json
    apps.dds_killed_leader_lockstep_acceptance=acceptance.json
    apps.dds_killed_leader_lockstep_failover=dds_failover_lockstep.json)
  add_test(NAME apps.dds_killed_leader_lockstep_equals_in_process
    COMMAND ${CMAKE_COMMAND} -DREFERENCE=${CMAKE_CURRENT_BINARY_DIR}/killed_leader/summary.json
            -DCANDIDATE=${_dir}/summary.json
            "-DPATHS=closed_loop_cost.total;closed_loop_cost.tracking;closed_loop_cost.input;time_to_converge_s;final_error.position_m;final_error.orientation_rad;final_error.velocity;x_O_final.0;x_O_final.1;x_O_final.2;min_obstacle_clearance_m;min_inter_agent_clearance_m;min_obstacle_separation;min_agent_separation;min_singularity_margin;min_arm_speed_margin;max_abs_input;max_obstacle_function;max_grasp_inconsistency;agents.1.max_tracking_residual;agents.2.max_tracking_residual;steps;transport.failover.failovers;transport.failover.failover_times_s.0;transport.failover.epoch;transport.failover.passive_instants;transport.inputs.deadlines_missed;transport.fallbacks.plan_keeper_inputs"
            -DREL_TOL=1e-9 -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_summaries.cmake)
  set_tests_properties(apps.dds_killed_leader_lockstep_equals_in_process PROPERTIES
    FIXTURES_REQUIRED "cotrans_dds_killed_leader;cotrans_killed_leader")
  # the same in real time (the plant waits for the live agents only, the followers detect the
  # death within the lease): the failover a few instants after the kill, the goal reached with
  # every constraint held
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_killed_leader_rt)
  add_test(NAME apps.dds_killed_leader_realtime_run
    COMMAND cotrans_cli run ${_dds_common} --duration 25 --domain 34 --speed-margin 0.06
            --kill-agent 1 --kill-at 5 --out ${_dir} --overwrite)
  set_tests_properties(apps.dds_killed_leader_realtime_run PROPERTIES TIMEOUT 600
    FIXTURES_SETUP cotrans_dds_killed_leader_rt)
  cotrans_summary_checks(cotrans_dds_killed_leader_rt ${_dir}/summary.json
    apps.dds_killed_leader_realtime_acceptance=acceptance.json
    apps.dds_killed_leader_realtime_failover=dds_failover_realtime.json)
  # and restarted, rejoining at 15 s, in real time: its cold first solve is late, the others take
  # the new epoch a few instants later; one rejoin, no further configuration
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_killed_leader_rt_rejoin)
  add_test(NAME apps.dds_killed_leader_realtime_rejoins_run
    COMMAND cotrans_cli run ${_dds_common} --duration 25 --domain 37 --speed-margin 0.06
            --kill-agent 1 --kill-at 5 --restart-at 15 --out ${_dir} --overwrite)
  set_tests_properties(apps.dds_killed_leader_realtime_rejoins_run PROPERTIES TIMEOUT 600
    FIXTURES_SETUP cotrans_dds_killed_leader_rt_rejoin)
  cotrans_summary_checks(cotrans_dds_killed_leader_rt_rejoin ${_dir}/summary.json
    apps.dds_killed_leader_realtime_rejoins_acceptance=acceptance.json
    apps.dds_killed_leader_realtime_rejoins_once=dds_failover_realtime_rejoin.json)
  # a follower (agent 3) killed at 5 s in real time: its writer's liveliness is lost, the leader
  # and agent 2 carry its robot (epoch 1: 1>2, passive 3), the goal reached with every
  # constraint held
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_killed_follower_rt)
  add_test(NAME apps.dds_killed_follower_realtime_run
    COMMAND cotrans_cli run ${_dds_common} --duration 25 --domain 39 --speed-margin 0.06
            --kill-agent 3 --kill-at 5 --out ${_dir} --overwrite)
  set_tests_properties(apps.dds_killed_follower_realtime_run PROPERTIES TIMEOUT 600
    FIXTURES_SETUP cotrans_dds_killed_follower_rt)
  cotrans_summary_checks(cotrans_dds_killed_follower_rt ${_dir}/summary.json
    apps.dds_killed_follower_realtime_acceptance=acceptance.json
    apps.dds_killed_follower_realtime_failover=dds_failover_realtime_follower.json)
  # the killed leader's process restarted with the same --id: it joins at 15 s of simulated time
  # as the lowest-priority follower (epoch 2: 2>3>1), lock-step
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_killed_leader_rejoin)
  add_test(NAME apps.dds_killed_leader_rejoins_run
    COMMAND cotrans_cli run ${_dds_common} --lockstep --duration 25 --domain 35 --kill-agent 1
            --kill-at 5 --restart-at 15 --out ${_dir} --overwrite)
  set_tests_properties(apps.dds_killed_leader_rejoins_run PROPERTIES TIMEOUT 600
    FIXTURES_SETUP cotrans_dds_killed_leader_rejoin)
  cotrans_summary_checks(cotrans_dds_killed_leader_rejoin ${_dir}/summary.json
    apps.dds_killed_leader_rejoins_acceptance=acceptance.json
    apps.dds_killed_leader_rejoins_as_lowest_priority=dds_failover_rejoin.json)

  # a follower's death (agent 3 at 5 s): nobody waits for its predictions; in lock-step the
  # state's `applied` tells every agent that its robot had no input, so the team drops it at 5.1 s
  # as in process (the leader stays), and the run equals the in-process one
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_killed_follower)
  set(_ip_dir ${CMAKE_CURRENT_BINARY_DIR}/killed_follower)
  add_test(NAME apps.cotrans_run_killed_follower
    COMMAND cotrans_cli run --solver sqp-rti --duration 30 --kill-agent 3 --kill-at 5 --no-plots
            --out ${_ip_dir} --overwrite)
  set_tests_properties(apps.cotrans_run_killed_follower PROPERTIES TIMEOUT 600
    FIXTURES_SETUP cotrans_killed_follower)
  add_test(NAME apps.dds_killed_follower_lockstep_run
    COMMAND cotrans_cli run ${_dds_common} --lockstep --duration 30 --domain 38 --kill-agent 3
            --kill-at 5 --out ${_dir} --overwrite)
  set_tests_properties(apps.dds_killed_follower_lockstep_run PROPERTIES TIMEOUT 600
    FIXTURES_SETUP cotrans_dds_killed_follower)
  add_test(NAME apps.dds_killed_follower_lockstep_equals_in_process
    COMMAND ${CMAKE_COMMAND} -DREFERENCE=${_ip_dir}/summary.json -DCANDIDATE=${_dir}/summary.json
            "-DPATHS=closed_loop_cost.total;closed_loop_cost.tracking;closed_loop_cost.input;time_to_converge_s;final_error.position_m;min_obstacle_clearance_m;min_inter_agent_clearance_m;min_singularity_margin;min_arm_speed_margin;max_abs_input;steps;transport.failover.failovers;transport.failover.failover_times_s.0;transport.failover.epoch;transport.failover.passive_instants;transport.inputs.deadlines_missed;transport.fallbacks.plan_keeper_inputs"
            -DREL_TOL=1e-9 -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_summaries.cmake)
  set_tests_properties(apps.dds_killed_follower_lockstep_equals_in_process PROPERTIES
    FIXTURES_REQUIRED "cotrans_dds_killed_follower;cotrans_killed_follower")
  cotrans_summary_checks(cotrans_dds_killed_follower ${_dir}/summary.json apps.dds_killed_follower_lockstep_acceptance=acceptance.json)
  # the same kill with a carry margin the rest cannot meet (agent 2 alone needs 76% of its input
  # bound to hold its share, 50% allowed): no failover, the team comes to a safe stop, every
  # constraint held, at rest; the dead agent is reported lost (exit 3), lock-step
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_killed_leader_safe_stop)
  add_test(NAME apps.dds_killed_leader_safe_stop_exits_3
    COMMAND sh -c "$<TARGET_FILE:cotrans_cli> run --transport dds --solver sqp-rti --no-plots --lockstep --duration 12 --domain 36 --kill-agent 1 --kill-at 5 --carry-margin 0.5 --out '${_dir}' --overwrite; test $? -eq 3")
  set_tests_properties(apps.dds_killed_leader_safe_stop_exits_3 PROPERTIES TIMEOUT 600
    FIXTURES_SETUP cotrans_dds_killed_leader_safe_stop)
  cotrans_summary_checks(cotrans_dds_killed_leader_safe_stop ${_dir}/summary.json apps.dds_killed_leader_safe_stop_held=dds_failover_safe_stop.json)
  # issue 16: two deaths (tests/apps/dds_two_deaths.sh): the leader at 3 s (agent 2 leads), then
  # agent 3 at 6 s: agent 2 cannot carry both passive robots, the team comes to a safe stop;
  # every hard constraint held, both deaths recorded, the plant ends the run (exit 3: agent 3
  # lost)
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_two_deaths)
  add_test(NAME apps.dds_two_deaths_run
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/dds_two_deaths.sh $<TARGET_FILE:cotrans_cli> ${_dir}
            20 3 6 15)
  set_tests_properties(apps.dds_two_deaths_run PROPERTIES TIMEOUT 600
    FIXTURES_SETUP cotrans_dds_two_deaths)
  cotrans_summary_checks(cotrans_dds_two_deaths ${_dir}/summary.json
    apps.dds_two_deaths_safe_stop=dds_two_deaths.json)

  # tiers (tests/CMakeLists.txt, cotrans_tier): the real-time runs and their checks run alone
  cotrans_tier(unit apps.dds_lockstep_with_drop_exits_2 apps.dds_agent_bad_id_exits_2
    apps.dds_lockstep_with_stall_exits_2 apps.dds_stall_factor_without_pace_exits_2)
  cotrans_tier(long apps.dds_lockstep_run apps.dds_lockstep_equals_in_process)
  cotrans_tier(closed_loop apps.dds_two_deaths_run apps.dds_two_deaths_safe_stop)
  cotrans_tier(closed_loop apps.dds_killed_leader_lockstep_run
    apps.dds_killed_leader_lockstep_acceptance apps.dds_killed_leader_lockstep_failover
    apps.dds_killed_leader_lockstep_equals_in_process
    apps.dds_killed_leader_rejoins_run apps.dds_killed_leader_rejoins_acceptance
    apps.dds_killed_leader_rejoins_as_lowest_priority
    apps.dds_killed_leader_safe_stop_exits_3 apps.dds_killed_leader_safe_stop_held
    apps.cotrans_run_killed_follower apps.dds_killed_follower_lockstep_run
    apps.dds_killed_follower_lockstep_equals_in_process
    apps.dds_killed_follower_lockstep_acceptance)
  cotrans_tier(realtime_dds
    apps.dds_drop20_delay30_run apps.dds_drop20_delay30_acceptance
    apps.dds_drop20_delay30_faults_counted
    apps.dds_duplicate_reorder_run apps.dds_duplicate_reorder_acceptance
    apps.dds_duplicate_reorder_faults_counted
    apps.dds_follower_killed_and_restarted_run apps.dds_follower_killed_and_restarted_acceptance
    apps.dds_follower_killed_and_restarted_held
    apps.dds_follower_killed_for_good_exits_3 apps.dds_follower_killed_for_good_stops_safely
    apps.dds_two_hosts_run apps.dds_two_hosts_acceptance
    apps.dds_interrupt_shuts_the_team_down
    apps.dds_paced_stalled_leader_run apps.dds_paced_stalled_leader_acceptance
    apps.dds_paced_stalled_leader_kept_plan
    apps.dds_failover_drop30_no_false_death_run apps.dds_failover_drop30_no_false_death_held
    apps.dds_stalled_leader_near_obstacle_run apps.dds_stalled_leader_near_obstacle_acceptance
    apps.dds_stalled_leader_near_obstacle_refused
    apps.dds_stalled_follower_run apps.dds_stalled_follower_acceptance
    apps.dds_stalled_follower_held
    apps.dds_paced_slowed_leader_run apps.dds_paced_slowed_leader_acceptance
    apps.dds_paced_slowed_leader_missed_deadlines
    apps.dds_paced_follower_killed_and_restarted_run
    apps.dds_paced_follower_killed_and_restarted_acceptance
    apps.dds_paced_follower_killed_and_restarted_kept_plan
    apps.dds_killed_leader_realtime_run apps.dds_killed_leader_realtime_acceptance
    apps.dds_killed_leader_realtime_failover
    apps.dds_killed_leader_realtime_rejoins_run apps.dds_killed_leader_realtime_rejoins_acceptance
    apps.dds_killed_leader_realtime_rejoins_once
    apps.dds_killed_follower_realtime_run apps.dds_killed_follower_realtime_acceptance
    apps.dds_killed_follower_realtime_failover)
  # paced runs share the wall clock with nothing else: a loaded machine misses more deadlines
  set_tests_properties(apps.dds_paced_stalled_leader_run apps.dds_paced_slowed_leader_run
    apps.dds_paced_follower_killed_and_restarted_run PROPERTIES RUN_SERIAL TRUE)
endif()

# Limits and ranges of scenario files (issues 16, 17; docs/scenario-format.md, "Limits and
# ranges"): `cotrans check` on a bad file exits 2 naming the file and the field, never crashes,
# hangs or runs out of memory. Each file is the paper scenario with one value replaced.
set(_bad_dir ${CMAKE_CURRENT_BINARY_DIR}/bad_scenarios)
file(MAKE_DIRECTORY ${_bad_dir})
set(_paper ${PROJECT_SOURCE_DIR}/scenarios/paper.yaml)
set(_aerial ${PROJECT_SOURCE_DIR}/scenarios/aerial.yaml)
# bad_check(NAME BASE FIND REPLACE EXPECT [DEEP COUNT] [PAD]): see check_bad_scenario.cmake
function(bad_check name base find replace expect)
  set(_deep "")
  set(_count 0)
  set(_pad 0)
  if(ARGC GREATER 6)
    set(_deep ${ARGV5})
    set(_count ${ARGV6})
  endif()
  if(ARGC GREATER 7)
    set(_pad ${ARGV7})
  endif()
  add_test(NAME apps.cotrans_check_bad_${name}_exits_2
    COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:cotrans_cli> -DBASE=${base} "-DFIND=${find}"
            "-DREPLACE=${replace}" -DOUT=${_bad_dir}/bad_${name}.yaml "-DEXPECT=${expect}"
            -DDEEP=${_deep} -DDEEP_COUNT=${_count} -DPAD_BYTES=${_pad}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_bad_scenario.cmake)
  set_tests_properties(apps.cotrans_check_bad_${name}_exits_2 PROPERTIES LABELS unit TIMEOUT 120)
endfunction()
bad_check(deep_parentheses ${_paper} "dt: 0.1 " "dt: @DEEP@0.1 "
  "bad_deep_parentheses.yaml:[0-9]+: dt: an expression of at most 256" lparen 100000)
bad_check(deep_signs ${_paper} "dt: 0.1 " "dt: \"@DEEP@0.1\" "
  "bad_deep_signs.yaml:[0-9]+: dt: an expression of at most 256" minus 100000)
bad_check(nested_expression ${_paper} "dt: 0.1 " "dt: @DEEP@0.1 "
  "bad_nested_expression.yaml:[0-9]+: dt: expression nested deeper than 32" lparen 40)
bad_check(deep_yaml ${_paper} "gravity: [0, 0, -9.81]" "gravity: @DEEP@"
  "bad_deep_yaml.yaml:[0-9]+: YAML nesting too deep" lbracket 600)
bad_check(huge_file ${_paper} "name: paper" "name: paper"
  "bad_huge_file.yaml: the file is [0-9]+ bytes, at most 1048576" "" 0 2000000)
bad_check(substeps ${_paper} "substeps: 1" "substeps: 1000000000"
  "bad_substeps.yaml: controller.substeps: integer in \\[1, 100\\]")
bad_check(horizon ${_paper} "horizon: 5 " "horizon: 100000 "
  "bad_horizon.yaml: horizon: at least 1 and at most 200")
bad_check(gravity ${_paper} "gravity: [0, 0, -9.81]" "gravity: [0, 0, 1e308]"
  "bad_gravity.yaml: gravity\\[2\\]: value in")
bad_check(weight_q ${_paper} "Q: 0.5 " "Q: 1e300 " "bad_weight_q.yaml: weights.Q\\[0\\]: value in")
bad_check(print_level ${_paper} "  max_iterations: 200" "  max_iterations: 200\\n  print_level: -5"
  "bad_print_level.yaml: solver.print_level: integer in \\[0, 12\\]")
bad_check(base_size ${_paper} "      a1_limits: [0, pi/2]"
  "      a1_limits: [0, pi/2]\\n      base_size: [-0.4, 0.6, 0.2]"
  "bad_base_size.yaml: agents\\[0\\].robot.base_size\\[0\\]: value in")
bad_check(follower_input_margin ${_paper} "  bound_follower_joints: true"
  "  bound_follower_joints: true\\n  bound_follower_inputs: true\\n  follower_input_margin: 1.5"
  "bad_follower_input_margin.yaml: controller.follower_input_margin: a value in \\[0, 1\\) expected")
bad_check(exact_follower_flag ${_paper} "  bound_follower_joints: true"
  "  bound_follower_joints: true\\n  exact_follower_kinematics: maybe"
  "bad_exact_follower_flag.yaml:[0-9]+: controller.exact_follower_kinematics: ")
# the follower input and singularity rows need the exact follower rows; those need n_i = m
bad_check(follower_inputs_without_exact_rows ${_paper} "  bound_follower_joints: true"
  "  bound_follower_joints: true\\n  bound_follower_inputs: true"
  "bad_follower_inputs_without_exact_rows.yaml: controller.bound_follower_inputs: needs controller.exact_follower_kinematics: true")
bad_check(follower_input_rates_without_inputs ${_paper} "  bound_follower_joints: true"
  "  bound_follower_joints: true\\n  bound_follower_input_rates: true"
  "bad_follower_input_rates_without_inputs.yaml: controller.bound_follower_input_rates: needs controller.bound_follower_inputs: true")
bad_check(soft_follower_inputs_without_inputs ${_paper} "  bound_follower_joints: true"
  "  bound_follower_joints: true\\n  soft_follower_inputs: true"
  "bad_soft_follower_inputs_without_inputs.yaml: controller.soft_follower_inputs: needs controller.bound_follower_inputs: true")
bad_check(exact_rows_of_redundant_agents ${_aerial} "  terminal: off"
  "  terminal: off\\n  exact_follower_kinematics: true"
  "bad_exact_rows_of_redundant_agents.yaml: controller.exact_follower_kinematics: the exact follower rows need n_i = m for every agent, and agents\\[0\\] \\('aerial1'\\) has 9 joints for a task of 6")
# the exact follower rows (opt-in) are valid and `check` builds the leader's FHOCP with them
add_test(NAME apps.cotrans_check_exact_follower_rows
  COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:cotrans_cli> -DBASE=${_paper}
          "-DFIND=  bound_follower_joints: true"
          "-DREPLACE=  bound_follower_joints: true\\n  exact_follower_kinematics: true\\n  bound_follower_singularity: true\\n  bound_follower_inputs: true\\n  bound_follower_input_rates: true\\n  soft_follower_inputs: true"
          -DOUT=${_bad_dir}/exact_follower_rows.yaml -DEXIT=0 "-DEXPECT=: valid"
          -DDEEP= -DDEEP_COUNT=0 -DPAD_BYTES=0 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_bad_scenario.cmake)
set_tests_properties(apps.cotrans_check_exact_follower_rows PROPERTIES LABELS unit)
bad_check(obstacle_centre ${_paper} "  - center: [2.5, -(1.5 + sqrt(2)/2), 1]" "  - center: [1e300, 0, 1]"
  "bad_obstacle_centre.yaml: obstacles\\[0\\].center\\[0\\]: value in")
bad_check(theta_limit ${_aerial} "      arm: default_aerial"
  "      arm: default_aerial\\n      theta_limit: 100"
  "bad_theta_limit.yaml: agents\\[0\\].robot.theta_limit: value in \\(0, pi/2\\)")
bad_check(base_inertia ${_aerial} "      arm: default_aerial"
  "      arm: default_aerial\\n      base_inertia: [0, 0, 0]"
  "bad_base_inertia.yaml: agents\\[0\\].robot.base_inertia: positive definite")
bad_check(fluid_density ${_aerial} "gravity: [0, 0, -9.81]"
  "gravity: [0, 0, -9.81]\nfluid: {density: 1e9}"
  "bad_fluid_density.yaml: fluid.density: value in")
bad_check(buoyancy_volume ${_aerial} "      arm: default_aerial"
  "      arm: default_aerial\n      base_buoyancy: {volume: -0.1}"
  "bad_buoyancy_volume.yaml:[0-9]+: agents\\[0\\].robot.base_buoyancy.volume: finite non-negative")
bad_check(start_in_obstacle ${_paper} "  - center: [2.5, -(1.5 + sqrt(2)/2), 1]"
  "  - center: [0, -(1.5 + sqrt(2)/2), 1]"
  "bad_start_in_obstacle.yaml: obstacles\\[0\\]: the object \\(plate\\) starts inside")
# a directory given as the scenario
add_test(NAME apps.cotrans_check_directory_exits_2
  COMMAND sh -c "out=$($<TARGET_FILE:cotrans_cli> check '${_bad_dir}' 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q 'bad_scenarios: is a directory'")
set_tests_properties(apps.cotrans_check_directory_exits_2 PROPERTIES LABELS unit)
# a goal that puts the object inside an obstacle: valid (exit 0), with a warning naming it
add_test(NAME apps.cotrans_check_goal_in_obstacle_warns
  COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:cotrans_cli> -DBASE=${_paper}
          "-DFIND=  - center: [2.5, -(1.5 + sqrt(2)/2), 1]" "-DREPLACE=  - center: [5, -(1.5 + sqrt(2)/2), 1]"
          -DOUT=${_bad_dir}/goal_in_obstacle.yaml -DEXIT=0
          "-DEXPECT=valid, [0-9]+ warning.*warning: object.goal: at the goal the object is inside obstacles\\[0\\]"
          -DDEEP= -DDEEP_COUNT=0 -DPAD_BYTES=0 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_bad_scenario.cmake)
set_tests_properties(apps.cotrans_check_goal_in_obstacle_warns PROPERTIES LABELS unit)
# the floating-base team is valid, and `check` built its controllers (the leader's LQR terminal
# weight included)
add_test(NAME apps.cotrans_check_aerial
  COMMAND cotrans_cli check ${_aerial})
set_tests_properties(apps.cotrans_check_aerial PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "scenario 'aerial' .*: valid")
# the floating-base team runs (issue 17: every floating-base leader used to fail building its
# terminal weight, then the runs diverged within 0.8 s because nothing held the 3 joints the
# 6-D task leaves free: the null-space controller of docs/model.md, "Over-actuated agents").
# 20 s simulated (the arms' return to their posture after the goal moves the box by up to
# 0.017 m until about 12 s; scenarios/aerial.yaml), decentralized under sqp-rti and ipopt, on the
# MuJoCo plant, and centralized: each converges with every hard constraint held.
# cotrans_solver_variants(NAME FILE GOLDEN RTI_TIER): runs FILE decentralized under sqp-rti
# (apps.cotrans_run_NAME_sqp-rti, in RTI_TIER) and ipopt, on the MuJoCo plant (sqp-rti) and
# centralized (sqp-rti), the last three in the long tier, each with its summary checked against
# tests/golden/GOLDEN (apps.NAME_<variant>_acceptance)
function(cotrans_solver_variants name file golden rti_tier)
  foreach(_variant sqp-rti ipopt mujoco centralized)
    set(_args --solver sqp-rti)
    if(_variant STREQUAL "ipopt")
      set(_args --solver ipopt)
    elseif(_variant STREQUAL "mujoco")
      set(_args --solver sqp-rti --plant mujoco)
    elseif(_variant STREQUAL "centralized")
      set(_args --solver sqp-rti --controller centralized)
    endif()
    set(_dir ${CMAKE_CURRENT_BINARY_DIR}/run_${name}_${_variant})
    add_test(NAME apps.cotrans_run_${name}_${_variant}
      COMMAND cotrans_cli run ${file} ${_args} --no-plots --overwrite --out ${_dir})
    set_tests_properties(apps.cotrans_run_${name}_${_variant} PROPERTIES TIMEOUT 900
      FIXTURES_SETUP cotrans_run_${name}_${_variant})
    cotrans_summary_checks(cotrans_run_${name}_${_variant} ${_dir}/summary.json
      apps.${name}_${_variant}_acceptance=${golden})
    set(_tier long)
    if(_variant STREQUAL "sqp-rti")
      set(_tier ${rti_tier})
    endif()
    cotrans_tier(${_tier} apps.cotrans_run_${name}_${_variant} apps.${name}_${_variant}_acceptance)
  endforeach()
endfunction()
cotrans_solver_variants(aerial ${_aerial} acceptance_aerial.json long)
# the underwater pair with buoyancy (issue 19; scenarios/underwater_pair.yaml): valid; 12 s
# simulated, decentralized under sqp-rti and ipopt, on the MuJoCo plant (which applies the
# buoyancy at each centre of buoyancy, sim/mujoco_model.hpp) and centralized: each converges
# with every hard constraint held. The sqp-rti run is the closed-loop tier's (a few seconds).
set(_underwater ${PROJECT_SOURCE_DIR}/scenarios/underwater_pair.yaml)
add_test(NAME apps.cotrans_check_underwater_pair
  COMMAND cotrans_cli check ${_underwater})
set_tests_properties(apps.cotrans_check_underwater_pair PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "scenario 'underwater_pair' .*: valid")
cotrans_solver_variants(underwater ${_underwater} acceptance_underwater.json closed_loop)
# A scenario's team as processes on DDS in lock-step on `domain`, equal to its in-process sqp-rti
# run of cotrans_solver_variants(<name> ...) on the summary's PATHS; closed_loop as that run is (a
# fixture of another tier would count twice in check_tiers).
function(cotrans_dds_lockstep name scenario domain paths)
  if(NOT COTRANS_WITH_DDS)
    return()
  endif()
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_${name}_lockstep)
  add_test(NAME apps.dds_${name}_lockstep_run
    COMMAND cotrans_cli run ${scenario} --transport dds --solver sqp-rti --no-plots --lockstep
            --domain ${domain} --out ${_dir} --overwrite)
  set_tests_properties(apps.dds_${name}_lockstep_run PROPERTIES TIMEOUT 600
    FIXTURES_SETUP cotrans_dds_${name}_lockstep)
  add_test(NAME apps.dds_${name}_lockstep_equals_in_process
    COMMAND ${CMAKE_COMMAND}
            -DREFERENCE=${CMAKE_CURRENT_BINARY_DIR}/run_${name}_sqp-rti/summary.json
            -DCANDIDATE=${_dir}/summary.json "-DPATHS=${paths}"
            -DREL_TOL=1e-9 -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_summaries.cmake)
  set_tests_properties(apps.dds_${name}_lockstep_equals_in_process PROPERTIES
    FIXTURES_REQUIRED "cotrans_dds_${name}_lockstep;cotrans_run_${name}_sqp-rti")
  cotrans_tier(closed_loop apps.dds_${name}_lockstep_run apps.dds_${name}_lockstep_equals_in_process)
endfunction()
set(_lockstep_paths "closed_loop_cost.total;time_to_converge_s;final_error.position_m;final_error.orientation_rad;x_O_final.0;x_O_final.1;x_O_final.2;min_inter_agent_clearance_m;min_singularity_margin;min_arm_speed_margin;max_abs_input;max_grasp_inconsistency;steps")
# the underwater pair (no obstacle) on domain 26
cotrans_dds_lockstep(underwater ${_underwater} 26 "${_lockstep_paths}")
# three aerial manipulators past three spheres at three heights (issue 19;
# scenarios/aerial_team.yaml): valid; 12 s simulated, decentralized under sqp-rti and ipopt, on
# the MuJoCo plant and centralized: each converges with every hard constraint held. The sqp-rti
# run is the closed-loop tier's (a few seconds).
set(_aerial_team ${PROJECT_SOURCE_DIR}/scenarios/aerial_team.yaml)
add_test(NAME apps.cotrans_check_aerial_team
  COMMAND cotrans_cli check ${_aerial_team})
set_tests_properties(apps.cotrans_check_aerial_team PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "scenario 'aerial_team' .*: valid"
  FAIL_REGULAR_EXPRESSION "warning")
cotrans_solver_variants(aerial_team ${_aerial_team} acceptance_aerial_team.json closed_loop)
# the aerial team on domain 20
cotrans_dds_lockstep(aerial_team ${_aerial_team} 20 "${_lockstep_paths};min_obstacle_clearance_m")
# a heterogeneous team, two aerial manipulators and a ground mobile manipulator from URDF, past
# one sphere (issue 19; scenarios/mixed_team.yaml; every null-space controller with its posture
# term): valid without a warning; 25 s simulated, decentralized under sqp-rti and ipopt, on the
# MuJoCo plant and centralized: each converges with every hard constraint held. The sqp-rti run
# is the closed-loop tier's (about 2 s).
set(_mixed_team ${PROJECT_SOURCE_DIR}/scenarios/mixed_team.yaml)
add_test(NAME apps.cotrans_check_mixed_team
  COMMAND cotrans_cli check ${_mixed_team})
set_tests_properties(apps.cotrans_check_mixed_team PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "scenario 'mixed_team' .*: valid"
  FAIL_REGULAR_EXPRESSION "warning")
cotrans_solver_variants(mixed_team ${_mixed_team} acceptance_mixed_team.json closed_loop)
# the mixed team on domain 60 (20-40: the apps' other teams, 41-47 and 50: tests/comm, 49-51,
# 53 and 71-74: ROS 2 and security)
cotrans_dds_lockstep(mixed_team ${_mixed_team} 60 "${_lockstep_paths};min_obstacle_clearance_m")
# issue 19: the aerial and mixed teams run for 40 s hold their goals (exit 0: converged, every
# hard constraint held). With the null-space posture term unprojected, its self-motion stiffness
# had a negative eigenvalue and drove aerial_team.yaml's aerial2's first pitch joint into its
# tightened limit 1.94 at 25.9 s (the box 0.19 m down, exit 1), and mixed_team.yaml's aerial1's
# pitch2 at 23.9 s with the aerial agents' default stiffness (docs/model.md, "Over-actuated
# agents"). About 9 s each (sqp-rti).
foreach(_team aerial_team mixed_team)
  set(_long_run ${CMAKE_CURRENT_BINARY_DIR}/${_team}_40s)
  add_test(NAME apps.${_team}_40s_holds_the_goal
    COMMAND sh -c "$<TARGET_FILE:cotrans_cli> run '${PROJECT_SOURCE_DIR}/scenarios/${_team}.yaml' --solver sqp-rti --duration 40 --no-plots --overwrite --out '${_long_run}'; rc=$?; echo \"exit $rc\"; test $rc -eq 0")
  set_tests_properties(apps.${_team}_40s_holds_the_goal PROPERTIES TIMEOUT 900)
  cotrans_tier(long apps.${_team}_40s_holds_the_goal)
endforeach()
# tests of open issues that fail today, registered with -DCOTRANS_OPEN_ISSUE_TESTS=ON
option(COTRANS_OPEN_ISSUE_TESTS "register the tests of open issues that fail today" OFF)
if(COTRANS_OPEN_ISSUE_TESTS)
  # issue 16: the obstacle north of the path and lower (tests/data/north_lower.yaml): every solver
  # must hold every hard constraint; today all three break the arm-speed and singularity bounds
  foreach(_solver sqp-rti sqp ipopt)
    add_test(NAME apps.north_lower_${_solver}_holds_every_constraint
      COMMAND sh -c "$<TARGET_FILE:cotrans_cli> run '${PROJECT_SOURCE_DIR}/tests/data/north_lower.yaml' --solver ${_solver} --no-plots --overwrite --out '${CMAKE_CURRENT_BINARY_DIR}/north_lower_${_solver}'; rc=$?; echo \"exit $rc\"; test $rc -eq 0")
    set_tests_properties(apps.north_lower_${_solver}_holds_every_constraint PROPERTIES
      LABELS long TIMEOUT 3000)
  endforeach()
  # issue 19: scenarios/aerial_team.yaml with the preset's 4 kg bases must converge with every
  # hard constraint held; today a follower's arm speed reaches 1.146 against 1 at t = 0.2 s (exit
  # 4; the team converges at 3.5 s since the posture term is projected, before it diverged): the
  # leader's rows of its followers' arm rates use the minimum-norm inverse, 0.16 rad/s there
  # (docs/scenario-format.md, "Shipped scenarios")
  set(_heavy ${CMAKE_CURRENT_BINARY_DIR}/aerial_team_4kg)
  add_test(NAME apps.aerial_team_4kg_bases_holds_every_constraint
    COMMAND sh -c "sed 's/base_mass: 2 /base_mass: 4 /' '${PROJECT_SOURCE_DIR}/scenarios/aerial_team.yaml' > '${_heavy}.yaml' && grep -q 'base_mass: 4 ' '${_heavy}.yaml' || exit 1; $<TARGET_FILE:cotrans_cli> run '${_heavy}.yaml' --solver sqp-rti --no-plots --overwrite --out '${_heavy}'; rc=$?; echo \"exit $rc\"; test $rc -eq 0")
  set_tests_properties(apps.aerial_team_4kg_bases_holds_every_constraint PROPERTIES
    LABELS long TIMEOUT 900)
endif()

# issue 19: two mobile bases with six-axis arms (tests/data/urdf_mobile_arms_6d.yaml): valid,
# and (open) every constraint held on the way to its goal
add_test(NAME apps.urdf_mobile_arms_6d_check
  COMMAND $<TARGET_FILE:cotrans_cli> check ${PROJECT_SOURCE_DIR}/tests/data/urdf_mobile_arms_6d.yaml)
cotrans_tier(unit apps.urdf_mobile_arms_6d_check)
if(COTRANS_OPEN_ISSUE_TESTS)
  add_test(NAME apps.urdf_mobile_arms_6d_sqp_rti_holds_every_constraint
    COMMAND $<TARGET_FILE:cotrans_cli> run ${PROJECT_SOURCE_DIR}/tests/data/urdf_mobile_arms_6d.yaml
            --solver sqp-rti --no-plots --overwrite
            --out ${CMAKE_CURRENT_BINARY_DIR}/urdf_mobile_arms_6d_sqp_rti)
  set_tests_properties(apps.urdf_mobile_arms_6d_sqp_rti_holds_every_constraint PROPERTIES
    LABELS long TIMEOUT 900)
endif()

include(${CMAKE_CURRENT_SOURCE_DIR}/generated.cmake)

# ---- tiers of the tests above (tests/CMakeLists.txt, cotrans_tier; CONTRIBUTING.md) ----
# A check of a run's outputs takes its run's tier: ctest adds a fixture's setup to any selection
# that holds a test requiring it, so a check in `unit` would pull its run into the fast tier.
# unit: bad input and the commands that do not simulate
cotrans_tier(unit
  apps.cotrans_check_model apps.cotrans_bad_option_exits_2 apps.cotrans_bad_value_exits_2
  apps.cotrans_mjcf apps.cotrans_run_bad_plant_dt_exits_2 apps.cotrans_run_bad_solver_exits_2
  apps.cotrans_run_bad_controller_exits_2 apps.cotrans_check_bad_file_exits_2
  apps.cotrans_check_missing_file_exits_2 apps.cotrans_run_bad_file_exits_2
  apps.cotrans_run_bad_plant_exits_2 apps.cotrans_run_centralized_rejects_disturbance_gain
  apps.cotrans_run_stall_factor_in_process_exits_2 apps.cotrans_run_pace_in_process_exits_2
  apps.cotrans_run_stall_at_without_agent_exits_2 apps.cotrans_run_stall_bad_agent_exits_2
  apps.cotrans_run_stall_centralized_exits_2 apps.cotrans_run_kill_without_kill_at_exits_2
  apps.cotrans_run_kill_at_without_agent_exits_2 apps.cotrans_run_restart_before_kill_exits_2
  apps.cotrans_run_kill_bad_agent_exits_2 apps.cotrans_run_kill_centralized_exits_2)
foreach(_scenario paper four_agents two_obstacles paper_faithful chain_arms urdf_team urdf_arms_6d
                  paper_torque)
  cotrans_tier(unit apps.cotrans_check_${_scenario})
endforeach()
cotrans_tier(unit apps.cotrans_check_expand_robots_needs_write_scenario_exits_2)
cotrans_tier(closed_loop apps.expanded_paper_runs_bit_identically
  apps.written_scenario_reruns_bit_identically apps.urdf_team_equals_paper)
cotrans_tier(unit apps.urdf_bad_ee_link_exits_2)
# closed_loop: short runs (under a second simulated) and the checks of what they wrote
cotrans_tier(closed_loop
  apps.cotrans_run_writes_outputs apps.cotrans_run_outputs_exist
  apps.cotrans_run_default_solver_is_sqp_rti apps.cotrans_effective_scenario_reruns apps.cotrans_run_plant_dt_override
  apps.cotrans_run_plant_dt_in_summary apps.cotrans_run_video_renders_at_the_end
  apps.cotrans_run_stalled_leader apps.stalled_leader_acceptance apps.stalled_leader_kept_plan
  apps.cotrans_run_killed_leader apps.killed_leader_acceptance apps.killed_leader_failover)
# long: the whole runs of the shipped scenarios (60 s simulated each) and their checks
cotrans_tier(long
  apps.cotrans_run_killed_leader_ipopt apps.killed_leader_ipopt_acceptance
  apps.killed_leader_ipopt_failover
  apps.cotrans_default_runs_main_job apps.paper_decentralized_acceptance
  apps.cotrans_run_paper_ipopt apps.paper_decentralized_golden apps.paper_ipopt_acceptance
  apps.cotrans_run_paper_centralized
  apps.paper_centralized_acceptance
  apps.cotrans_run_paper_centralized_sqp-rti apps.paper_centralized_sqp-rti_acceptance
  apps.cotrans_run_paper_mujoco apps.cotrans_render_writes_frames_and_video)
foreach(_scenario four_agents two_obstacles)
  cotrans_tier(long apps.cotrans_run_${_scenario} apps.${_scenario}_acceptance)
endforeach()
foreach(_scenario four_agents two_obstacles chain_arms)
  cotrans_tier(long apps.cotrans_run_${_scenario}_sqp-rti apps.${_scenario}_sqp-rti_acceptance)
endforeach()
foreach(_solver sqp sqp-rti)
  cotrans_tier(long apps.cotrans_run_paper_${_solver} apps.paper_${_solver}_acceptance
    apps.paper_${_solver}_cost_within_2_percent_of_ipopt)
endforeach()
foreach(_expect acceptance mujoco_welds)
  cotrans_tier(long apps.paper_mujoco_${_expect})
endforeach()
foreach(_case heavy light seeded disturbed)
  cotrans_tier(long apps.cotrans_run_paper_mujoco_${_case}
    apps.paper_mujoco_${_case}_mismatch_acceptance)
endforeach()
