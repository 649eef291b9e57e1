semap_add_stage(interact articulation.cpp temporal_difference.cpp trajectory.cpp)
