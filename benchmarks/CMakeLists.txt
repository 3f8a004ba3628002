find_package(benchmark REQUIRED)
add_executable(cotrans_bench_model bench_model.cpp)
target_link_libraries(cotrans_bench_model PRIVATE cotrans benchmark::benchmark_main cotrans_warnings)

# the solvers' benchmark measures the SQP against Ipopt (IpoptSolver, --solver ipopt)
if(COTRANS_WITH_IPOPT)
  add_executable(cotrans_bench_solvers bench_solvers.cpp)
  target_link_libraries(cotrans_bench_solvers PRIVATE cotrans benchmark::benchmark_main
                        cotrans_warnings)
  target_compile_definitions(cotrans_bench_solvers PRIVATE
                             COTRANS_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
endif()

if(COTRANS_WITH_DDS)
  add_executable(cotrans_bench_dds bench_dds.cpp)
  target_link_libraries(cotrans_bench_dds PRIVATE cotrans_dds benchmark::benchmark_main
                        cotrans_warnings)
endif()
