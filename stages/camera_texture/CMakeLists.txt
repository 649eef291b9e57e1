# The camera's textures of the map's planes: semap-fixtures' knobs and semap-fronts' gap lines.
add_library(semap_camera_texture STATIC camera_texture.cpp plane_textures.cpp)
target_include_directories(semap_camera_texture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(semap_camera_texture PUBLIC semap_planes)
