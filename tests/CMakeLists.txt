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
  model/test_agent_terms_derivatives.cpp
  model/test_coupled_jacobian.cpp
  ocp/test_agent_ocp.cpp
  ocp/test_centralized_ocp.cpp
  solver/test_ocp_qp.cpp
  solver/test_nlp.cpp
  solver/test_sqp_solver.cpp
  solver/test_solver_factory.cpp
  agent/test_controllers.cpp
  agent/test_receding_plan.cpp
  agent/test_run_stats.cpp
  agent/test_plan_keeper.cpp
  io/test_scenario_yaml.cpp
  io/test_scenario_generator.cpp
  io/test_urdf_robot.cpp
  sim/test_closed_loop.cpp
  sim/test_constraint_monitor.cpp
  sim/test_cost_unit.cpp
  sim/test_plant.cpp
  sim/test_decentralized_agent.cpp
  agent/test_team_configuration.cpp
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
  # a stand-in for a stock ROS 2 node (tests/ros2/ros2_node.c, the apps.dds_ros2_* tests): its
  # types from its own IDL, written from ros2/cotrans/msg by ROS 2's rules (msg_to_idl.py)
  file(GLOB _ros2_msgs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/ros2/cotrans/msg/*.msg)
  find_program(COTRANS_MSG_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  set(_ros2_idl ${CMAKE_CURRENT_BINARY_DIR}/ros2_idl/cotrans_ros2.idl)
  add_custom_command(OUTPUT ${_ros2_idl}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/ros2_idl
    COMMAND ${COTRANS_MSG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/ros2/msg_to_idl.py ${_ros2_idl}
            ${_ros2_msgs}
    DEPENDS ${_ros2_msgs} ${CMAKE_CURRENT_SOURCE_DIR}/ros2/msg_to_idl.py)
  # ROS 2's types are final (rmw_cyclonedds writes plain CDR: no XCDR2 headers)
  idlc_generate(TARGET cotrans_ros2_idl FILES ${_ros2_idl} DEFAULT_EXTENSIBILITY final)
  add_executable(ros2_node ros2/ros2_node.c)
  target_link_libraries(ros2_node PRIVATE CycloneDDS::ddsc cotrans_ros2_idl m)
  target_compile_options(ros2_node PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
  if(COTRANS_DDS_SECURITY_PLUGIN_DIR)
    target_compile_definitions(ros2_node PRIVATE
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
# no function over 100 lines without its reason written above it (CONTRIBUTING.md, "Functions")
find_program(COTRANS_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME tests.functions_at_most_100_lines
  COMMAND ${COTRANS_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/tools/function_length.py 100 src apps
          include benchmarks tools fuzz examples python
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME tests.function_length_check_catches_a_long_function
  COMMAND ${COTRANS_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/tools/function_length.py 100
          ${CMAKE_CURRENT_SOURCE_DIR}/data/long-function)
set_tests_properties(tests.function_length_check_catches_a_long_function PROPERTIES
  PASS_REGULAR_EXPRESSION "tooLong: 103 lines, over 100, no reason")
cotrans_tier(unit tests.functions_at_most_100_lines
  tests.function_length_check_catches_a_long_function)

if(COTRANS_BUILD_APPS)
  add_subdirectory(apps)
endif()

if(COTRANS_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# The installed package from outside: each test installs a tree to a scratch prefix
# (<build>/tests/<WORK>/prefix) and configures, builds and runs a separate CMake project against
# it (tests/install/run_consumer.cmake; SCRIPT: another script that includes it). Tier `long`.
#   cotrans_install_test(NAME <test> WORK <dir> [DIR <consumer project>] [EXES <exe>,...]
#                        [UNFINDABLE <package>,...] [SCRIPT <script>] [TIMEOUT <s>, default 900]
#                        [TREE <dir> [TREE_UNFINDABLE <package>,...]
#                                    [TREE_OPTIONS <-Dvar=value>...]])
# EXES: the consumer's executables, each must exit 0 (default consumer); UNFINDABLE: packages the
# consumer may not find (CMAKE_DISABLE_FIND_PACKAGE_<package>); TREE: install not this build but
# this source tree configured into <build>/tests/<TREE> with TREE_OPTIONS, this build's compilers
# and launcher, and the TREE_UNFINDABLE packages unfindable, and built there.
function(cotrans_install_test)
  cmake_parse_arguments(PARSE_ARGV 0 _it ""
                        "NAME;WORK;DIR;EXES;UNFINDABLE;SCRIPT;TIMEOUT;TREE;TREE_UNFINDABLE"
                        "TREE_OPTIONS")
  if(_it_UNPARSED_ARGUMENTS OR NOT _it_NAME OR NOT _it_WORK)
    message(FATAL_ERROR "cotrans_install_test: NAME and WORK expected, got '${ARGN}'")
  endif()
  if(NOT _it_SCRIPT)
    set(_it_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/install/run_consumer.cmake)
  endif()
  if(NOT _it_TIMEOUT)
    set(_it_TIMEOUT 900)
  endif()
  set(_args -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/${_it_WORK})
  if(_it_DIR)
    list(APPEND _args -DCONSUMER_DIR=${_it_DIR})
  endif()
  if(_it_EXES)
    list(APPEND _args -DCONSUMER_EXE=${_it_EXES})
  endif()
  if(_it_UNFINDABLE)
    list(APPEND _args -DUNFINDABLE=${_it_UNFINDABLE})
  endif()
  if(_it_TREE)
    # the build's compilers and launcher (ccache), so that the tree compiles as this one does
    set(_opts ${_it_TREE_OPTIONS} -DCMAKE_C_COMPILER=${CMAKE_C_COMPILER}
              -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER})
    if(CMAKE_CXX_COMPILER_LAUNCHER)
      list(APPEND _opts -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                        -DCMAKE_C_COMPILER_LAUNCHER=${CMAKE_C_COMPILER_LAUNCHER})
    endif()
    string(JOIN "," _opts ${_opts})
    list(APPEND _args -DTREE_DIR=${CMAKE_CURRENT_BINARY_DIR}/${_it_TREE}
                      "-DTREE_OPTIONS=${_opts}" "-DTREE_GENERATOR=${CMAKE_GENERATOR}")
    if(_it_TREE_UNFINDABLE)
      list(APPEND _args -DTREE_UNFINDABLE=${_it_TREE_UNFINDABLE})
    endif()
  endif()
  add_test(NAME ${_it_NAME} COMMAND ${CMAKE_COMMAND} ${_args} -P ${_it_SCRIPT})
  set_tests_properties(${_it_NAME} PROPERTIES TIMEOUT ${_it_TIMEOUT})
  cotrans_tier(long ${_it_NAME})
endfunction()

# find_package(cotrans): every component, the MuJoCo bridge too
cotrans_install_test(NAME install.find_package_consumer WORK install_consumer
                     DIR ${CMAKE_CURRENT_SOURCE_DIR}/install/consumer)
# find_package(cotrans COMPONENTS model): the model library alone, with Ipopt, yaml-cpp, MuJoCo
# and Cyclone DDS unfindable
cotrans_install_test(NAME install.model_component_consumer WORK install_model_consumer
                     DIR ${CMAKE_CURRENT_SOURCE_DIR}/install/model_consumer EXES model_consumer
                     UNFINDABLE PkgConfig,yaml-cpp,mujoco,CycloneDDS)
# examples/ against the installed package: a team defined in C++ without a scenario file, and
# the paper team stepped from a user's loop (equal to runDecentralized bit for bit), each run to
# its goal with every constraint held
cotrans_install_test(NAME install.examples WORK install_examples DIR ${PROJECT_SOURCE_DIR}/examples
                     EXES team_in_cpp,step_by_step UNFINDABLE mujoco,CycloneDDS)
# the shipped scenarios as installed, checked where they are: those that name URDF files find
# them (../robots, installed beside scenarios/)
if(COTRANS_BUILD_APPS)
  add_test(NAME install.scenarios_find_their_robots
    COMMAND ${CMAKE_COMMAND} -DBINARY_DIR=${PROJECT_BINARY_DIR} -DCLI=$<TARGET_FILE:cotrans_cli>
            -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/install_scenarios
            -P ${CMAKE_CURRENT_SOURCE_DIR}/install/check_installed_scenarios.cmake)
  cotrans_tier(long install.scenarios_find_their_robots)
endif()
# README.md's C++ example (its first ```cmake and ```cpp blocks) built the same way against the
# installed package and run: it exits 0 only when the paper team converged with every hard
# constraint held
cotrans_install_test(NAME install.readme_example WORK readme_example
                     SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/install/run_readme_example.cmake)
# the libraries without Ipopt (COTRANS_WITH_IPOPT=OFF): this source tree configured with Ipopt's
# pkg-config unfindable and without the tests, the CLI, the benchmarks, the Python bindings, MuJoCo
# and DDS into a tree of its own, its five libraries built and installed; find_package(cotrans COMPONENTS solvers),
# with pkg-config, yaml-cpp, MuJoCo and Cyclone DDS unfindable, then solves a small OCP with the
# SQP, and makeSolver("ipopt") throws the reason (tests/install/solvers_consumer). The tree is kept:
# 4 s when it is up to date, 822 s when it was compiled without a cache entry (2 cores shared
# with another build; ccache then serves a new tree at the same place)
cotrans_install_test(NAME install.solvers_without_ipopt WORK install_solvers_without_ipopt
                     TIMEOUT 2400 DIR ${CMAKE_CURRENT_SOURCE_DIR}/install/solvers_consumer
                     EXES solvers_consumer
                     UNFINDABLE PkgConfig,yaml-cpp,mujoco,CycloneDDS
                     TREE without_ipopt_tree TREE_UNFINDABLE PkgConfig
                     TREE_OPTIONS -DCMAKE_BUILD_TYPE=Release -DCOTRANS_WITH_IPOPT=OFF
                                  -DCOTRANS_BUILD_APPS=OFF -DCOTRANS_BUILD_TESTS=OFF
                                  -DCOTRANS_BUILD_PYTHON=OFF
                                  -DCOTRANS_BUILD_BENCHMARKS=OFF -DCOTRANS_WITH_MUJOCO=OFF
                                  -DCOTRANS_WITH_DDS=OFF)

# issue 17: an independent participant that publishes forged samples to a running team (the
# idlc-generated C types through Cyclone's C API only; used by tests/apps/dds_forged.sh)
if(COTRANS_WITH_DDS)
  add_executable(forge_samples comm/forge_samples.cpp)
  target_link_libraries(forge_samples PRIVATE CycloneDDS::ddsc cotrans_idl)
  # the recorder of the message fuzzer's seeds (fuzz/record_corpus.sh)
  add_executable(record_samples ${PROJECT_SOURCE_DIR}/tools/record_samples.cpp)
  target_link_libraries(record_samples PRIVATE cotrans_dds cotrans_warnings)
endif()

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
