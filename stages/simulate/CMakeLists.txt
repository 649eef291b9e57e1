find_package(embree 3 REQUIRED)
semap_add_stage(simulate scene.cpp truth.cpp kitchen.cpp raycaster.cpp sensors.cpp poses.cpp simulate.cpp dataset_writer.cpp)
target_link_libraries(semap_simulate PUBLIC embree opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
