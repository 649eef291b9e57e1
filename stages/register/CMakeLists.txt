# The registration library; the semap-register executable joins when the stage is complete.
add_library(semap_register STATIC planar_icp.cpp)
target_include_directories(semap_register PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(semap_register PUBLIC semap_common)
