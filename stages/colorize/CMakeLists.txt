semap_add_stage(colorize colorize.cpp)
