file(GLOB_RECURSE CURESIM_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)

configure_file(${CMAKE_CURRENT_SOURCE_DIR}/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/curesim/version.hpp @ONLY)

add_custom_target(curesim_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/generated/curesim/git_commit.hpp
          -P ${CMAKE_SOURCE_DIR}/cmake/write_git_commit.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/curesim/git_commit.hpp
  COMMENT "Recording the git commit")

add_library(curesim_core STATIC ${CURESIM_CORE_SOURCES})
add_dependencies(curesim_core curesim_git_commit)
target_include_directories(curesim_core
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_BINARY_DIR}/generated
  PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(curesim_core
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE yaml-cpp NLopt::nlopt ${HDF5_C_LIBRARIES} ${HDF5_HL_LIBRARIES})
target_compile_definitions(curesim_core PRIVATE ${HDF5_DEFINITIONS})
