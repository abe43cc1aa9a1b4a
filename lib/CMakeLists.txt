# One static library per area, each linking only the areas below it (docs/style.md):
#
#   common, signals -> config -> plant -> estimation, control, loop -> io -> runner -> app
#
# The loop (block interfaces and the closed loop) knows the plant and the signals the blocks
# exchange, not the estimators and controllers themselves: the runner plugs those in.
#
# Each area's public headers live in lib/<area>/include/curesim/<area>/ and that directory is
# on the include path of the area and of the areas above it only, so an upward include does not
# compile. scripts/check_include_graph.py checks the same order from the sources (a ctest test).
function(curesim_add_area area)
  cmake_parse_arguments(PARSE_ARGV 1 AREA "" "" "DEPENDS;PRIVATE_LIBS")
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/src/*.cpp)
  if(sources)
    add_library(curesim_${area} STATIC ${sources})
    target_include_directories(curesim_${area} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/${area}/include)
    target_link_libraries(curesim_${area} PUBLIC ${AREA_DEPENDS} PRIVATE ${AREA_PRIVATE_LIBS})
  else()  # headers only
    add_library(curesim_${area} INTERFACE)
    target_include_directories(curesim_${area} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/${area}/include)
    target_link_libraries(curesim_${area} INTERFACE ${AREA_DEPENDS})
  endif()
endfunction()

configure_file(${CMAKE_CURRENT_SOURCE_DIR}/common/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/curesim/version.hpp @ONLY)
add_custom_target(curesim_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/generated/curesim/git_commit.hpp
          -P ${CMAKE_SOURCE_DIR}/cmake/write_git_commit.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/curesim/git_commit.hpp
  COMMENT "Recording the git commit")

curesim_add_area(common DEPENDS Threads::Threads)
target_include_directories(curesim_common PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_dependencies(curesim_common curesim_git_commit)
curesim_add_area(signals DEPENDS Eigen3::Eigen)
curesim_add_area(config DEPENDS curesim_common PRIVATE_LIBS ${CURESIM_YAML_CPP} ${HDF5_C_LIBRARIES})
target_include_directories(curesim_config PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(curesim_config PRIVATE ${HDF5_DEFINITIONS})
curesim_add_area(plant DEPENDS curesim_config curesim_signals)
curesim_add_area(estimation DEPENDS curesim_plant)
curesim_add_area(control DEPENDS curesim_plant PRIVATE_LIBS NLopt::nlopt)
curesim_add_area(loop DEPENDS curesim_plant)
curesim_add_area(io DEPENDS curesim_loop
                 PRIVATE_LIBS ${HDF5_C_LIBRARIES} ${HDF5_HL_LIBRARIES} nlohmann_json::nlohmann_json)
target_include_directories(curesim_io PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(curesim_io PRIVATE ${HDF5_DEFINITIONS})
curesim_add_area(runner DEPENDS curesim_io curesim_estimation curesim_control)
