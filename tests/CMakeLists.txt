find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per area: every tests/<area>/*_test.cpp is compiled into curesim_<area>_tests.
# Adding a test is adding a file.
function(curesim_add_test_area area)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(curesim_${area}_tests ${sources})
  target_include_directories(curesim_${area}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${HDF5_INCLUDE_DIRS})
  target_link_libraries(curesim_${area}_tests PRIVATE curesim_runner GTest::gtest_main
                        ${HDF5_C_LIBRARIES} ${HDF5_HL_LIBRARIES})
  target_compile_definitions(curesim_${area}_tests PRIVATE
    CURESIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    CURESIM_EXECUTABLE="$<TARGET_FILE:curesim>")
  add_dependencies(curesim_${area}_tests curesim)
  gtest_discover_tests(curesim_${area}_tests
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
    DISCOVERY_TIMEOUT 60)
endfunction()

foreach(area config plant estimation control loop io runner app)
  curesim_add_test_area(${area})
endforeach()

# The areas of lib/ include each other without a cycle (the build's per-area include paths forbid
# an upward include; this checks the sources themselves, new files included).
add_test(NAME Architecture.IncludeGraphBetweenAreasIsAcyclic
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/architecture/include_graph_test.sh)

# kill -9 of `curesim run` at random moments leaves no temporary after the next run, and never a
# file at the target that differs from a clean run's.
add_test(NAME RunFile.KillNineAtRandomMomentsLeavesNothingOrTheWholeFile
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/kill_run_test.sh $<TARGET_FILE:curesim>
                 ${CMAKE_SOURCE_DIR})
set_tests_properties(RunFile.KillNineAtRandomMomentsLeavesNothingOrTheWholeFile PROPERTIES
                     TIMEOUT 120)

# Every loader of user input under libFuzzer (clang, ASan + UBSan): the regression corpus once, then
# a bounded fuzz from the seed corpus (tests/fuzz/run_fuzzers.sh; skipped without clang).
add_test(NAME Fuzz.LoadersSurviveTheRegressionCorpusAndABoundedFuzz
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzzers.sh ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/fuzz 20)
set_tests_properties(Fuzz.LoadersSurviveTheRegressionCorpusAndABoundedFuzz PROPERTIES
                     LABELS "fuzz" TIMEOUT 900 SKIP_RETURN_CODE 77)

# The shell paths of `curesim sweep`, end to end: GNU parallel (scripts/sweep-parallel.sh), and a
# Slurm job array (scripts/slurm/submit.sh) on a single-node cluster that the test starts on
# localhost (needs root, skipped otherwise). Both compare their files with a local -j1 sweep.
add_test(NAME SweepScripts.GnuParallelMatchesTheLocalSweep
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/parallel/parallel_sweep_test.sh $<TARGET_FILE:curesim>)
set_tests_properties(SweepScripts.GnuParallelMatchesTheLocalSweep PROPERTIES LABELS "sweep" TIMEOUT 300)
add_test(NAME SweepScripts.SlurmJobArrayMatchesTheLocalSweep
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_sweep_test.sh $<TARGET_FILE:curesim>)
set_tests_properties(SweepScripts.SlurmJobArrayMatchesTheLocalSweep PROPERTIES
                     LABELS "slurm" TIMEOUT 600 SKIP_RETURN_CODE 77)
