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
  target_link_libraries(curesim_${area}_tests PRIVATE curesim_core GTest::gtest_main
                        ${HDF5_C_LIBRARIES} ${HDF5_HL_LIBRARIES})
  target_compile_definitions(curesim_${area}_tests PRIVATE
    CURESIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    CURESIM_EXECUTABLE="$<TARGET_FILE:curesim>")
  add_dependencies(curesim_${area}_tests curesim)
  gtest_discover_tests(curesim_${area}_tests
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
    DISCOVERY_TIMEOUT 60)
endfunction()

foreach(area config plant sim io control estimation app)
  curesim_add_test_area(${area})
endforeach()
