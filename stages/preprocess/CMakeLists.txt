semap_add_stage(preprocess preprocess.cpp)
