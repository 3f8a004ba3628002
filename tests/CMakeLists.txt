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
  solver/test_sqp_solver.cpp
  agent/test_controllers.cpp
  io/test_scenario_yaml.cpp
  io/test_scenario_generator.cpp
  sim/test_closed_loop.cpp
  sim/test_constraint_monitor.cpp
  sim/test_plant.cpp
  sim/test_decentralized_agent.cpp
  comm/test_faults.cpp
  comm/test_validation.cpp
  io/test_results.cpp
  io/test_files.cpp)
if(COTRANS_WITH_MUJOCO)
  list(APPEND COTRANS_TEST_SOURCES sim/test_mujoco_model.cpp sim/test_mujoco_plant.cpp)
endif()
if(COTRANS_WITH_DDS)
  list(APPEND COTRANS_TEST_SOURCES comm/test_dds.cpp)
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
gtest_discover_tests(cotrans_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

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

# issue 17: an independent participant that publishes forged samples to a running team (the
# idlc-generated C types through Cyclone's C API only; used by tests/apps/dds_forged.sh)
if(COTRANS_WITH_DDS)
  add_executable(forge_samples comm/forge_samples.cpp)
  target_link_libraries(forge_samples PRIVATE CycloneDDS::ddsc cotrans_idl)
endif()
