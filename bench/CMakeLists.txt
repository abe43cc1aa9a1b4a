# Benchmarks: not tests, not run by ctest. Build with `cmake --build <dir> --target curesim_mpc_step_bench`.
add_executable(curesim_mpc_step_bench mpc_step_bench.cpp)
target_link_libraries(curesim_mpc_step_bench PRIVATE curesim_core)
