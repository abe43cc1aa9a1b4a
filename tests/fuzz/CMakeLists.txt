# libFuzzer targets for every loader of user input (CURESIM_BUILD_FUZZ=ON, clang only; see
# tests/fuzz/run_fuzzers.sh, which the suite runs when clang is on the machine).
foreach(name scenario override sweep tolerance)
  add_executable(curesim_fuzz_${name} ${name}_fuzz.cpp)
  target_link_libraries(curesim_fuzz_${name} PRIVATE curesim_config)
  target_link_options(curesim_fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
