semap_add_stage(surfaces surfaces.cpp surface_file.cpp)
