cmake_minimum_required(VERSION 3.22)
project(cotrans VERSION 0.1.0 DESCRIPTION "Decentralized cooperative object transportation with NMPC"
        LANGUAGES C CXX)

# ccache, when installed (scripts/install-deps.sh installs it), unless a launcher is given: the
# model's templates take minutes to compile, and the sanitizer trees rebuild the same sources
option(COTRANS_USE_CCACHE "compile through ccache when it is found" ON)
find_program(COTRANS_CCACHE ccache)
if(COTRANS_USE_CCACHE AND COTRANS_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  # through cmake/ccache_launcher.sh: paths relative to this source tree, so that clones share
  set(CMAKE_CXX_COMPILER_LAUNCHER ${PROJECT_SOURCE_DIR}/cmake/ccache_launcher.sh)
  set(CMAKE_C_COMPILER_LAUNCHER ${PROJECT_SOURCE_DIR}/cmake/ccache_launcher.sh)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

option(COTRANS_BUILD_TESTS "Build the test suite" ON)
option(COTRANS_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(COTRANS_BUILD_APPS "Build the cotrans command-line tool" ON)
option(COTRANS_WITH_MUJOCO "Build the MuJoCo bridge (cross-checks, plant)" ON)
option(COTRANS_WITH_DDS "Build the DDS transport (Cyclone DDS): agents as processes" ON)
option(COTRANS_WITH_IPOPT "Build the Ipopt NLP solver (the reference); OFF: sqp, sqp-rti only" ON)
option(COTRANS_BUILD_PYTHON "Build the Python bindings in python/ (pybind11; docs/python.md)" ON)
option(COTRANS_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only; fuzz/run.sh)" OFF)
if(COTRANS_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "COTRANS_BUILD_FUZZERS needs clang (CC=clang CXX=clang++), see fuzz/run.sh")
  endif()
  # every translation unit instrumented for coverage and checked by ASan and UBSan
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
# robots from URDF (io/urdf_robot.hpp): urdfdom (its CMake config: urdfdom::urdfdom_model, which
# brings console_bridge and tinyxml)
find_package(urdfdom REQUIRED)
if(COTRANS_WITH_IPOPT)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
endif()
# header-only, used privately by the result writers (not needed by consumers)
find_package(nlohmann_json 3 REQUIRED)

# warnings for our own targets only (not exported)
add_library(cotrans_warnings INTERFACE)
# (the C++-only ones not on C: idlc's generated cotrans.c is compiled in cotrans_dds)
# in the order they always had on C++, so that ccache'd objects stay valid
target_compile_options(cotrans_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       $<$<COMPILE_LANGUAGE:CXX>:-Wnon-virtual-dtor -Wold-style-cast> -Wcast-align
                       $<$<COMPILE_LANGUAGE:CXX>:-Woverloaded-virtual>)

# ---- the libraries, one per group of layers (CONTRIBUTING.md, "Dependencies point one way") ----
#   cotrans_model    common, model, problem       Eigen only (and the threads of the worker pool)
#   cotrans_solvers  solver                       + Ipopt (private; COTRANS_WITH_IPOPT)
#   cotrans_control  ocp, agent, comm (no DDS)
#   cotrans_sim      sim (no MuJoCo, no DDS)
#   cotrans_io       io                           + yaml-cpp, urdfdom, nlohmann-json (private)
#   cotrans          all of the above (an interface target)
# and the bridges cotrans_mujoco and cotrans_dds below. find_package(cotrans COMPONENTS ...)
# finds a library with only the dependencies it needs (cmake/cotransConfig.cmake.in).
find_package(Threads REQUIRED)
function(cotrans_layer_library name)
  add_library(${name} ${ARGN})
  add_library(cotrans::${name} ALIAS ${name})
  target_include_directories(${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${name} PRIVATE $<BUILD_INTERFACE:cotrans_warnings>)
  target_compile_features(${name} PUBLIC cxx_std_20)
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

cotrans_layer_library(cotrans_model
  src/common/parallel.cpp
  src/common/text.cpp
  src/model/robot.cpp
  src/model/object.cpp
  src/model/grasp.cpp
  src/model/coupled.cpp
  src/model/team.cpp
  src/model/constraints.cpp
  src/model/distance.cpp
  src/model/mjcf.cpp
  src/model/mismatch.cpp
  src/model/agent_terms_derivatives.cpp
  src/model/coupled_jacobian.cpp
  src/problem/spec_checker.cpp
  src/problem/transport_problem.cpp)
target_link_libraries(cotrans_model PUBLIC Eigen3::Eigen Threads::Threads)

cotrans_layer_library(cotrans_solvers
  src/solver/nlp.cpp
  src/solver/ocp_qp.cpp
  src/solver/sqp_solver.cpp
  src/solver/solver_factory.cpp)
target_link_libraries(cotrans_solvers PUBLIC cotrans_model)
if(COTRANS_WITH_IPOPT)
  target_sources(cotrans_solvers PRIVATE src/solver/ipopt_solver.cpp)
  target_link_libraries(cotrans_solvers PRIVATE PkgConfig::IPOPT)
endif()
# cotrans/solver/config.hpp: COTRANS_HAS_IPOPT, 1 or 0 (generated, installed with the headers)
set(COTRANS_HAS_IPOPT 0)
if(COTRANS_WITH_IPOPT)
  set(COTRANS_HAS_IPOPT 1)
endif()
configure_file(cmake/config.hpp.in ${PROJECT_BINARY_DIR}/generated/include/cotrans/solver/config.hpp
               @ONLY)
target_include_directories(cotrans_solvers PUBLIC
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated/include>)

cotrans_layer_library(cotrans_control
  src/ocp/agent_ocp.cpp
  src/ocp/centralized_ocp.cpp
  src/agent/agent_controller.cpp
  src/agent/fallback.cpp
  src/agent/plan_keeper.cpp
  src/agent/run_stats.cpp
  src/agent/centralized_controller.cpp
  src/agent/controller_settings.cpp
  src/agent/decentralized_agent.cpp
  src/agent/team_configuration.cpp
  src/agent/team_task.cpp
  src/comm/validation.cpp
  src/comm/wire_size.cpp)
target_link_libraries(cotrans_control PUBLIC cotrans_solvers)

cotrans_layer_library(cotrans_sim
  src/sim/scenario.cpp
  src/sim/plant.cpp
  src/sim/plant_fallback.cpp
  src/sim/closed_loop.cpp
  src/sim/team_controllers.cpp
  src/sim/constraint_monitor.cpp
  src/sim/cost_unit.cpp)
target_link_libraries(cotrans_sim PUBLIC cotrans_control)

cotrans_layer_library(cotrans_io
  src/io/results.cpp
  src/io/files.cpp
  src/io/scenario_yaml.cpp
  src/io/scenario_generator.cpp
  src/io/urdf_robot.cpp)
target_link_libraries(cotrans_io PUBLIC cotrans_sim PRIVATE yaml-cpp urdfdom::urdfdom_model
                      $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
# the shipped scenarios/paper.yaml is the built-in paper scenario: embed it as a string literal
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/paper.yaml COTRANS_PAPER_YAML)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/paper.yaml)
configure_file(cmake/paper_scenario_yaml.hpp.in
               ${PROJECT_BINARY_DIR}/generated/paper_scenario_yaml.hpp @ONLY)
target_include_directories(cotrans_io PRIVATE $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)

add_library(cotrans INTERFACE)
add_library(cotrans::cotrans ALIAS cotrans)
target_link_libraries(cotrans INTERFACE cotrans_io)
set(COTRANS_LAYER_LIBRARIES cotrans_model cotrans_solvers cotrans_control cotrans_sim cotrans_io)

# ---- MuJoCo bridge ----
if(COTRANS_WITH_MUJOCO)
  find_package(mujoco REQUIRED)
  add_library(cotrans_mujoco src/sim/mujoco_model.cpp src/sim/mujoco_plant.cpp)
  add_library(cotrans::cotrans_mujoco ALIAS cotrans_mujoco)
  target_include_directories(cotrans_mujoco PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(cotrans_mujoco PUBLIC cotrans_sim mujoco::mujoco
                        PRIVATE $<BUILD_INTERFACE:cotrans_warnings>)
  set_target_properties(cotrans_mujoco PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()

# ---- DDS transport: the messages of idl/cotrans.idl over Cyclone DDS ----
# the shipped config/cyclonedds-ros2.xml is the configuration of --ros2: embed it as a literal
# (src/comm/dds.cpp; generated whatever COTRANS_WITH_DDS says: the fuzz build compiles dds.cpp)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/config/cyclonedds-ros2.xml COTRANS_ROS2_XML)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CMAKE_CURRENT_SOURCE_DIR}/config/cyclonedds-ros2.xml)
configure_file(cmake/cyclonedds_ros2_xml.hpp.in
               ${PROJECT_BINARY_DIR}/generated/cyclonedds_ros2_xml.hpp @ONLY)
if(COTRANS_WITH_DDS)
  find_package(CycloneDDS REQUIRED)
  idlc_generate(TARGET cotrans_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/cotrans.idl
                DEFAULT_EXTENSIBILITY final)
  add_library(cotrans_dds src/comm/dds.cpp src/comm/dds_security.cpp src/sim/dds_team.cpp)
  add_library(cotrans::cotrans_dds ALIAS cotrans_dds)
  # DDS Security (--security): Cyclone's builtin plugins; Debian puts them in a private
  # directory (libddsc0debian), which dlopen does not search, so the path is compiled in
  find_path(COTRANS_DDS_SECURITY_PLUGIN_DIR libdds_security_auth.so
    HINTS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian
    PATH_SUFFIXES libddsc0debian
    DOC "directory of Cyclone DDS's security plugins (libdds_security_{auth,ac,crypto}.so)")
  if(COTRANS_DDS_SECURITY_PLUGIN_DIR)
    set_source_files_properties(src/comm/dds_security.cpp PROPERTIES COMPILE_DEFINITIONS
      "COTRANS_DDS_SECURITY_PLUGIN_DIR=\"${COTRANS_DDS_SECURITY_PLUGIN_DIR}\"")
  else()
    message(STATUS "Cyclone DDS security plugins not found in libddsc0debian: --security leaves them to the loader's search path")
  endif()
  target_include_directories(cotrans_dds PRIVATE $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
  target_include_directories(cotrans_dds PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(cotrans_dds PUBLIC cotrans_sim PRIVATE CycloneDDS::ddsc
                        $<BUILD_INTERFACE:cotrans_idl> $<BUILD_INTERFACE:cotrans_warnings>)
  set_target_properties(cotrans_dds PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()

if(COTRANS_BUILD_APPS)
  if(NOT COTRANS_WITH_DDS)
    message(FATAL_ERROR "COTRANS_BUILD_APPS needs COTRANS_WITH_DDS (cotrans agent, plant)")
  endif()
  if(NOT COTRANS_WITH_MUJOCO)
    message(FATAL_ERROR "COTRANS_BUILD_APPS needs COTRANS_WITH_MUJOCO (the model check uses MuJoCo)")
  endif()
  add_subdirectory(apps/cotrans)
endif()

if(COTRANS_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(COTRANS_BUILD_TESTS)
  if(NOT COTRANS_WITH_IPOPT)
    # the suite checks the SQP against Ipopt and runs the CLI with its default solver, ipopt;
    # the library without Ipopt is tested by install.solvers_without_ipopt of an Ipopt build
    message(FATAL_ERROR "COTRANS_BUILD_TESTS needs COTRANS_WITH_IPOPT (the tests compare with "
                        "Ipopt); configure with -DCOTRANS_BUILD_TESTS=OFF")
  endif()
  enable_testing()
  add_subdirectory(tests)
endif()

if(COTRANS_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

if(COTRANS_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# ---- install and package config: find_package(cotrans) ----
set(_targets ${COTRANS_LAYER_LIBRARIES} cotrans)
if(COTRANS_WITH_MUJOCO)
  list(APPEND _targets cotrans_mujoco)
endif()
if(COTRANS_WITH_DDS)
  list(APPEND _targets cotrans_dds)
endif()
install(TARGETS ${_targets} EXPORT cotransTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/generated/include/cotrans/solver/config.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cotrans/solver)
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/cotrans/scenarios)
# the URDF files the scenarios name as ../robots/...
install(DIRECTORY robots/ DESTINATION ${CMAKE_INSTALL_DATADIR}/cotrans/robots)
if(COTRANS_WITH_DDS)
  install(FILES config/cyclonedds-ros2.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/cotrans/config)
endif()
install(EXPORT cotransTargets NAMESPACE cotrans:: FILE cotransTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cotrans)
set(COTRANS_WITH_MUJOCO_CONFIG ${COTRANS_WITH_MUJOCO})
set(COTRANS_WITH_DDS_CONFIG ${COTRANS_WITH_DDS})
set(COTRANS_WITH_IPOPT_CONFIG ${COTRANS_WITH_IPOPT})
configure_package_config_file(cmake/cotransConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cotransConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cotrans)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cotransConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cotransConfig.cmake ${PROJECT_BINARY_DIR}/cotransConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cotrans)
