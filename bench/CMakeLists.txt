# Benchmarks: not tests, not run by ctest; scripts/bench.sh builds and runs them all.
add_executable(curesim_mpc_step_bench mpc_step_bench.cpp)
target_link_libraries(curesim_mpc_step_bench PRIVATE curesim_runner)
add_executable(curesim_dekf_update_bench dekf_update_bench.cpp)
target_link_libraries(curesim_dekf_update_bench PRIVATE curesim_runner)
add_executable(curesim_run_file_write_bench run_file_write_bench.cpp)
target_link_libraries(curesim_run_file_write_bench PRIVATE curesim_runner)
target_compile_definitions(curesim_run_file_write_bench PRIVATE
                           CURESIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
