add_executable(curesim main.cpp)
target_link_libraries(curesim PRIVATE curesim_core CLI11::CLI11)
