semap_add_stage(interact articulation.cpp trajectory.cpp)
