# Examples of the library, built against an installed cotrans (CTest install.examples builds
# and runs them): cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<prefix>
cmake_minimum_required(VERSION 3.22)
project(cotrans_examples LANGUAGES CXX)
find_package(cotrans 0.1 REQUIRED COMPONENTS sim)
add_executable(team_in_cpp team_in_cpp.cpp)
target_link_libraries(team_in_cpp PRIVATE cotrans::cotrans_sim)
# the paper team stepped from a user's loop (ClosedLoop + DecentralizedAgent): reads the built-in
# paper scenario, so it needs the io component
find_package(cotrans 0.1 REQUIRED COMPONENTS io)
add_executable(step_by_step step_by_step.cpp)
target_link_libraries(step_by_step PRIVATE cotrans::cotrans_io)
