semap_add_stage(interact articulation.cpp picture.cpp temporal_difference.cpp trajectory.cpp)
