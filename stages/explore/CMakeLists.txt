semap_add_stage(explore coverage.cpp strategies.cpp)
target_link_libraries(semap_explore PUBLIC semap_simulate semap_evaluate nlohmann_json::nlohmann_json)
