semap_add_stage(fronts fronts.cpp hypotheses_io.cpp picture.cpp texture_walk.cpp)
target_link_libraries(semap_fronts PUBLIC semap_fixtures)
