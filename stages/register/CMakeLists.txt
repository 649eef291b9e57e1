semap_add_stage(register planar_icp.cpp register.cpp)
