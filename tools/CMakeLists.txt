add_executable(semap-inspect inspect/main.cpp)
target_link_libraries(semap-inspect PRIVATE semap_common CLI11::CLI11)
