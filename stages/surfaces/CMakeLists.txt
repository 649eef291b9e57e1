semap_add_stage(surfaces surfaces.cpp)
