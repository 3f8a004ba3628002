# A user of the solvers alone, from a cotrans built with -DCOTRANS_WITH_IPOPT=OFF:
# find_package(cotrans COMPONENTS solvers) links the SQP without Ipopt. run_consumer.cmake
# configures this project with pkg-config (Ipopt's), yaml-cpp, MuJoCo and Cyclone DDS made
# unfindable, so the configure fails if the package still looked for Ipopt.
cmake_minimum_required(VERSION 3.22)
project(cotrans_solvers_consumer LANGUAGES CXX)
find_package(cotrans 0.1 REQUIRED COMPONENTS solvers)
if(cotrans_WITH_IPOPT OR TARGET PkgConfig::IPOPT)
  message(FATAL_ERROR "a cotrans built without Ipopt: cotrans_WITH_IPOPT is '${cotrans_WITH_IPOPT}'")
endif()
add_executable(solvers_consumer main.cpp)
target_link_libraries(solvers_consumer PRIVATE cotrans::cotrans_solvers)
