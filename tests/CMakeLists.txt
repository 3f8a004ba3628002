find_package(GTest REQUIRED)
include(GoogleTest)

set(COTRANS_TEST_SOURCES
  common/test_dual.cpp
  common/test_parallel.cpp
  model/test_robot.cpp
  model/test_grasp.cpp
  model/test_coupled.cpp
  model/test_team.cpp
  model/test_constraints.cpp
  model/test_distance.cpp
  model/test_allocation.cpp
  model/test_object.cpp
  model/test_mismatch.cpp
  ocp/test_agent_ocp.cpp
  ocp/test_centralized_ocp.cpp
  solver/test_ocp_qp.cpp
  solver/test_nlp.cpp
  solver/test_sqp_solver.cpp
  agent/test_controllers.cpp
  agent/test_plan_keeper.cpp
  io/test_scenario_yaml.cpp
  io/test_scenario_generator.cpp
  sim/test_closed_loop.cpp
  sim/test_constraint_monitor.cpp
  sim/test_plant.cpp
  sim/test_decentralized_agent.cpp
  sim/test_team_configuration.cpp
  comm/test_faults.cpp
  comm/test_validation.cpp
  io/test_results.cpp
  io/test_files.cpp
  problem/test_transport_problem.cpp)
if(COTRANS_WITH_MUJOCO)
  list(APPEND COTRANS_TEST_SOURCES sim/test_mujoco_model.cpp sim/test_mujoco_plant.cpp)
endif()
if(COTRANS_WITH_DDS)
  list(APPEND COTRANS_TEST_SOURCES comm/test_dds.cpp)
endif()

# A tree that runs only some of the tests (the tsan one, tests/sanitizers/run.sh) builds only
# their sources: a list of paths under tests/, empty for all.
set(COTRANS_TEST_SOURCES_ONLY "" CACHE STRING "build cotrans_tests from only these sources (empty: all)")
if(COTRANS_TEST_SOURCES_ONLY)
  foreach(_src ${COTRANS_TEST_SOURCES_ONLY})
    if(NOT _src IN_LIST COTRANS_TEST_SOURCES)
      message(FATAL_ERROR "COTRANS_TEST_SOURCES_ONLY: '${_src}' is not a test source of this build")
    endif()
  endforeach()
  set(COTRANS_TEST_SOURCES ${COTRANS_TEST_SOURCES_ONLY})
endif()
add_executable(cotrans_tests ${COTRANS_TEST_SOURCES})
target_link_libraries(cotrans_tests PRIVATE cotrans GTest::gtest_main yaml-cpp cotrans_warnings
                      nlohmann_json::nlohmann_json)
target_compile_definitions(cotrans_tests PRIVATE COTRANS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(COTRANS_WITH_MUJOCO)
  target_link_libraries(cotrans_tests PRIVATE cotrans_mujoco)
endif()
if(COTRANS_WITH_DDS)
  target_link_libraries(cotrans_tests PRIVATE cotrans_dds)
  # a foreign participant on the team's domain for the secure-mode tests (tests/apps)
  add_executable(dds_intruder comm/dds_intruder.c)
  target_link_libraries(dds_intruder PRIVATE CycloneDDS::ddsc cotrans_idl)
  target_compile_options(dds_intruder PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
  if(COTRANS_DDS_SECURITY_PLUGIN_DIR)
    target_compile_definitions(dds_intruder PRIVATE
      COTRANS_DDS_SECURITY_PLUGIN_DIR="${COTRANS_DDS_SECURITY_PLUGIN_DIR}")
  endif()
endif()

# ---- test tiers (CONTRIBUTING.md, "Test tiers") ----
# Every CTest carries exactly one of these labels:
#   unit          fast (each < ~30 s on the 2-core CI machine): ctest --test-dir build/release -L unit -j2
#   closed_loop   closed-loop simulations (each seconds to a few minutes)
#   long          whole 60 s runs and whole builds (install, sanitizers, fuzzers)
#   realtime_dds  the team as processes over DDS in real time; RUN_SERIAL, because a run that
#                 shares the cores with other tests misses its sampling deadlines
# cotrans_tier(<label> <test>...) gives the tests their label (and RUN_SERIAL for realtime_dds);
# tests.every_test_has_a_tier fails while any test has none.
function(cotrans_tier label)
  if(NOT label MATCHES "^(unit|closed_loop|long|realtime_dds)$")
    message(FATAL_ERROR "cotrans_tier: '${label}' is not a tier (unit closed_loop long realtime_dds)")
  endif()
  if(label STREQUAL "realtime_dds")
    set_tests_properties(${ARGN} PROPERTIES LABELS ${label} RUN_SERIAL TRUE)
  else()
    set_tests_properties(${ARGN} PROPERTIES LABELS ${label})
  endif()
endfunction()

# The gtests of cotrans_tests are put in tiers by name (gtest filter patterns, measured times in
# CONTRIBUTING.md); every test no pattern names is `unit`.
set(COTRANS_GTESTS_CLOSED_LOOP
  ClosedLoop.*
  SqpSolver.MatchesIpoptOnTheCentralizedProblemAlongThePaperClosedLoop
  Results.*)
set(COTRANS_GTESTS_LONG
  SqpSolver.MatchesIpoptOnTheLeaderAndFollowersAlongThePaperClosedLoop)
string(JOIN ":" _closed_loop ${COTRANS_GTESTS_CLOSED_LOOP})
string(JOIN ":" _long ${COTRANS_GTESTS_LONG})
gtest_discover_tests(cotrans_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-${_closed_loop}:${_long}"
                     PROPERTIES TIMEOUT 600 LABELS unit)
# (an empty filter would discover every test a second time)
if(_closed_loop)
  gtest_discover_tests(cotrans_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "${_closed_loop}"
                       PROPERTIES TIMEOUT 900 LABELS closed_loop)
endif()
if(_long)
  gtest_discover_tests(cotrans_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "${_long}"
                       PROPERTIES TIMEOUT 1800 LABELS long)
endif()

add_test(NAME tests.every_test_has_a_tier
  COMMAND ${CMAKE_COMMAND} -DCTEST=${CMAKE_CTEST_COMMAND} -DBINARY_DIR=${PROJECT_BINARY_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_tiers.cmake)
cotrans_tier(unit tests.every_test_has_a_tier)

# the layers point one way (CONTRIBUTING.md), and the check fails on an upward include
add_test(NAME tests.layers_point_one_way
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
add_test(NAME tests.layer_check_catches_an_upward_include
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/data/layer-violation
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
set_tests_properties(tests.layer_check_catches_an_upward_include PROPERTIES
  PASS_REGULAR_EXPRESSION "upward.hpp \\(model\\) includes the higher layer sim")
cotrans_tier(unit tests.layers_point_one_way tests.layer_check_catches_an_upward_include)

if(COTRANS_BUILD_APPS)
  add_subdirectory(apps)
endif()

# find_package(cotrans) from an installed tree, in a separate CMake project
add_test(NAME install.find_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DBINARY_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer
    -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install/consumer
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run_consumer.cmake)
set_tests_properties(install.find_package_consumer PROPERTIES TIMEOUT 900)
# find_package(cotrans COMPONENTS model): the model library alone, with Ipopt, yaml-cpp, MuJoCo
# and Cyclone DDS unfindable
add_test(NAME install.model_component_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DBINARY_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_model_consumer
    -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install/model_consumer
    -DCONSUMER_EXE=model_consumer -DUNFINDABLE=PkgConfig,yaml-cpp,mujoco,CycloneDDS
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run_consumer.cmake)
set_tests_properties(install.model_component_consumer PROPERTIES TIMEOUT 900)
# examples/ against the installed package: a team defined in C++ without a scenario file, and
# the paper team stepped from a user's loop (equal to runDecentralized bit for bit), each run to
# its goal with every constraint held
add_test(NAME install.examples
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DBINARY_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_examples
    -DCONSUMER_DIR=${PROJECT_SOURCE_DIR}/examples
    -DCONSUMER_EXE=team_in_cpp,step_by_step -DUNFINDABLE=mujoco,CycloneDDS
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run_consumer.cmake)
set_tests_properties(install.examples PROPERTIES TIMEOUT 900)
# README.md's C++ example (its first ```cmake and ```cpp blocks) built the same way against the
# installed package and run: it exits 0 only when the paper team converged with every hard
# constraint held
add_test(NAME install.readme_example
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DBINARY_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/readme_example
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run_readme_example.cmake)
set_tests_properties(install.readme_example PROPERTIES TIMEOUT 900)

# issue 17: an independent participant that publishes forged samples to a running team (the
# idlc-generated C types through Cyclone's C API only; used by tests/apps/dds_forged.sh)
if(COTRANS_WITH_DDS)
  add_executable(forge_samples comm/forge_samples.cpp)
  target_link_libraries(forge_samples PRIVATE CycloneDDS::ddsc cotrans_idl)
  # the recorder of the message fuzzer's seeds (fuzz/record_corpus.sh)
  add_executable(record_samples ${PROJECT_SOURCE_DIR}/tools/record_samples.cpp)
  target_link_libraries(record_samples PRIVATE cotrans_dds cotrans_warnings)
endif()
cotrans_tier(long install.find_package_consumer install.model_component_consumer
             install.examples install.readme_example)

# Sanitizers (CONTRIBUTING.md, "Sanitizers and fuzzing"): each test configures the preset into a
# tree of its own under this build, builds cotrans_tests there with clang at -O1 (g++ took three
# times as long and 8 GB for one OCP translation unit under ASan) and runs it. A compiler
# launcher of this build (ccache) is passed on. COST: started first, so that their builds overlap
# the rest of the suite.
option(COTRANS_SANITIZER_TESTS "CTests that build and run the asan and tsan presets" ON)
if(COTRANS_SANITIZER_TESTS AND COTRANS_WITH_DDS AND COTRANS_WITH_MUJOCO)
  set(_launcher "")
  if(CMAKE_CXX_COMPILER_LAUNCHER)
    set(_launcher "CCACHE_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}")
  endif()
  foreach(_case asan_unit tsan_threads)
    string(REGEX REPLACE "_.*" "" _preset ${_case})
    add_test(NAME sanitizers.${_case}
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/sanitizers/run.sh ${_preset} ${PROJECT_SOURCE_DIR}
              ${CMAKE_CURRENT_BINARY_DIR}/sanitizers/${_preset})
    set_tests_properties(sanitizers.${_case} PROPERTIES TIMEOUT 3000 COST 10000
      ENVIRONMENT "${_launcher}" FAIL_REGULAR_EXPRESSION "(Address|Thread|Leak|UndefinedBehavior)Sanitizer")
    cotrans_tier(long sanitizers.${_case})
  endforeach()
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/sanitizers)
endif()

# Fuzzing: fuzz/run.sh <seconds-per-target> configures its own clang build of the libFuzzer
# targets in $FUZZ_BUILD_DIR, builds them and runs each for the given time; exit 0 when no
# target found a crash. Added when the script exists at configure time.
set(COTRANS_FUZZ_SECONDS 60 CACHE STRING "seconds each fuzz target runs in fuzz.targets_run_clean")
if(EXISTS ${PROJECT_SOURCE_DIR}/fuzz/run.sh)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fuzz)
  add_test(NAME fuzz.targets_run_clean
    COMMAND sh ${PROJECT_SOURCE_DIR}/fuzz/run.sh ${COTRANS_FUZZ_SECONDS}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fuzz)
  set_tests_properties(fuzz.targets_run_clean PROPERTIES TIMEOUT 3000 COST 5000
    ENVIRONMENT "FUZZ_BUILD_DIR=${CMAKE_CURRENT_BINARY_DIR}/fuzz;JOBS=2")
  cotrans_tier(long fuzz.targets_run_clean)
endif()
