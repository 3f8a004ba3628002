# libFuzzer targets (COTRANS_BUILD_FUZZERS, clang only): a separate configure with clang, see
# fuzz/run.sh, which configures, builds and runs them. Every translation unit is compiled with
# -fsanitize=fuzzer-no-link,address,undefined (set in the top-level CMakeLists.txt). The targets
# link only the library sources the scenario reader needs (common, model, io/scenario*), not the
# solvers and controllers.
add_library(cotrans_fuzz_core STATIC
  ${PROJECT_SOURCE_DIR}/src/common/parallel.cpp
  ${PROJECT_SOURCE_DIR}/src/model/robot.cpp
  ${PROJECT_SOURCE_DIR}/src/model/object.cpp
  ${PROJECT_SOURCE_DIR}/src/model/grasp.cpp
  ${PROJECT_SOURCE_DIR}/src/model/coupled.cpp
  ${PROJECT_SOURCE_DIR}/src/model/team.cpp
  ${PROJECT_SOURCE_DIR}/src/model/constraints.cpp
  ${PROJECT_SOURCE_DIR}/src/model/distance.cpp
  ${PROJECT_SOURCE_DIR}/src/model/mismatch.cpp
  ${PROJECT_SOURCE_DIR}/src/io/scenario.cpp
  ${PROJECT_SOURCE_DIR}/src/io/scenario_yaml.cpp)
target_include_directories(cotrans_fuzz_core PUBLIC ${PROJECT_SOURCE_DIR}/include
                           PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(cotrans_fuzz_core PUBLIC Eigen3::Eigen Threads::Threads yaml-cpp
                      PRIVATE cotrans_warnings)
target_compile_features(cotrans_fuzz_core PUBLIC cxx_std_20)

foreach(_fuzzer fuzz_scenario fuzz_expression)
  add_executable(${_fuzzer} ${_fuzzer}.cpp)
  target_link_libraries(${_fuzzer} PRIVATE cotrans_fuzz_core cotrans_warnings)
  target_link_options(${_fuzzer} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
