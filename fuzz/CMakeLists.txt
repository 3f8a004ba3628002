# libFuzzer targets (COTRANS_BUILD_FUZZERS, clang only): a separate configure with clang, see
# fuzz/run.sh, which configures, builds and runs them. Every translation unit is compiled with
# -fsanitize=fuzzer-no-link,address,undefined (set in the top-level CMakeLists.txt). The targets
# link only the library sources the scenario reader needs (common, model, problem, the
# controllers' settings, sim/scenario, io/scenario*), not the solvers and controllers.
add_library(cotrans_fuzz_core STATIC
  ${PROJECT_SOURCE_DIR}/src/common/parallel.cpp
  ${PROJECT_SOURCE_DIR}/src/common/text.cpp
  ${PROJECT_SOURCE_DIR}/src/model/robot.cpp
  ${PROJECT_SOURCE_DIR}/src/model/object.cpp
  ${PROJECT_SOURCE_DIR}/src/model/grasp.cpp
  ${PROJECT_SOURCE_DIR}/src/model/coupled.cpp
  ${PROJECT_SOURCE_DIR}/src/model/team.cpp
  ${PROJECT_SOURCE_DIR}/src/model/constraints.cpp
  ${PROJECT_SOURCE_DIR}/src/model/distance.cpp
  ${PROJECT_SOURCE_DIR}/src/model/mismatch.cpp
  ${PROJECT_SOURCE_DIR}/src/problem/spec_checker.cpp
  ${PROJECT_SOURCE_DIR}/src/problem/transport_problem.cpp
  ${PROJECT_SOURCE_DIR}/src/agent/controller_settings.cpp
  ${PROJECT_SOURCE_DIR}/src/agent/team_task.cpp
  ${PROJECT_SOURCE_DIR}/src/sim/scenario.cpp
  ${PROJECT_SOURCE_DIR}/src/io/scenario_yaml.cpp
  ${PROJECT_SOURCE_DIR}/src/io/urdf_robot.cpp
  ${PROJECT_SOURCE_DIR}/src/io/files.cpp)
target_include_directories(cotrans_fuzz_core PUBLIC ${PROJECT_SOURCE_DIR}/include
                           PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(cotrans_fuzz_core PUBLIC Eigen3::Eigen Threads::Threads yaml-cpp
                      urdfdom::urdfdom_model PRIVATE cotrans_warnings)
target_compile_features(cotrans_fuzz_core PUBLIC cxx_std_20)

foreach(_fuzzer fuzz_scenario fuzz_expression fuzz_urdf)
  add_executable(${_fuzzer} ${_fuzzer}.cpp)
  target_link_libraries(${_fuzzer} PRIVATE cotrans_fuzz_core cotrans_warnings)
  target_link_options(${_fuzzer} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()

# The CDR decoding of every message type (fuzz_messages): the DDS layer's decoder and validator
# (src/comm/dds.cpp, validation.cpp and what they name), without the controllers or the solvers.
find_package(CycloneDDS QUIET)
if(CycloneDDS_FOUND)
  idlc_generate(TARGET cotrans_fuzz_idl FILES ${PROJECT_SOURCE_DIR}/idl/cotrans.idl
                DEFAULT_EXTENSIBILITY final)
  add_library(cotrans_fuzz_messages_core STATIC
    ${PROJECT_SOURCE_DIR}/src/comm/dds.cpp
    ${PROJECT_SOURCE_DIR}/src/comm/dds_security.cpp
    ${PROJECT_SOURCE_DIR}/src/comm/validation.cpp
    ${PROJECT_SOURCE_DIR}/src/agent/fallback.cpp
    ${PROJECT_SOURCE_DIR}/src/agent/run_stats.cpp
    ${PROJECT_SOURCE_DIR}/src/solver/nlp.cpp)
  target_link_libraries(cotrans_fuzz_messages_core PUBLIC cotrans_fuzz_core CycloneDDS::ddsc
                        cotrans_fuzz_idl PRIVATE cotrans_warnings)
  # (the embedded config/cyclonedds-ros2.xml of --ros2)
  target_include_directories(cotrans_fuzz_messages_core PRIVATE ${PROJECT_BINARY_DIR}/generated)
  add_executable(fuzz_messages fuzz_messages.cpp)
  target_link_libraries(fuzz_messages PRIVATE cotrans_fuzz_messages_core cotrans_warnings)
  target_link_options(fuzz_messages PRIVATE -fsanitize=fuzzer,address,undefined)
else()
  message(STATUS "Cyclone DDS not found: no fuzz_messages target")
endif()
