file(GLOB CURESIM_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(curesim ${CURESIM_APP_SOURCES})
target_link_libraries(curesim PRIVATE curesim_runner CLI11::CLI11)
