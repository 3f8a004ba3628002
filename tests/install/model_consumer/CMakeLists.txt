# A model-only user: find_package(cotrans COMPONENTS model) links the kinematics and dynamics
# without the solvers, io or sim. run_consumer.cmake configures this project with Ipopt's
# pkg-config, yaml-cpp, MuJoCo and Cyclone DDS made unfindable, so the configure fails if the
# model component needed any of them.
cmake_minimum_required(VERSION 3.22)
project(cotrans_model_consumer LANGUAGES CXX)
find_package(cotrans 0.1 REQUIRED COMPONENTS model)
if(TARGET PkgConfig::IPOPT OR TARGET yaml-cpp)
  message(FATAL_ERROR "COMPONENTS model found Ipopt or yaml-cpp")
endif()
add_executable(model_consumer main.cpp)
target_link_libraries(model_consumer PRIVATE cotrans::cotrans_model)
