find_package(embree 3 REQUIRED)
find_package(urdfdom REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(assimp REQUIRED)
semap_add_stage(simulate scene.cpp truth.cpp kitchen.cpp raycaster.cpp sensors.cpp poses.cpp simulate.cpp dataset_writer.cpp
  xacro.cpp xacro_expression.cpp urdf_scene.cpp classify.cpp episodes.cpp path.cpp simulate_config.cpp)
target_include_directories(semap_simulate PRIVATE ${urdfdom_INCLUDE_DIRS})
find_package(console_bridge REQUIRED)
target_link_libraries(semap_simulate PUBLIC semap_import PRIVATE ${urdfdom_LIBRARIES} ${console_bridge_LIBRARIES} tinyxml2::tinyxml2 assimp::assimp PUBLIC embree opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
