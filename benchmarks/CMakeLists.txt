find_package(benchmark REQUIRED)
semap_find_pcl()
# Open3D is a benchmark peer only: without it the peer rows are left out.
find_package(Open3D QUIET)

add_executable(bench_preprocess bench_preprocess.cpp)
target_link_libraries(bench_preprocess PRIVATE semap_preprocess semap_generate_cloud benchmark::benchmark ${PCL_LIBRARIES} OpenMP::OpenMP_CXX)
target_include_directories(bench_preprocess PRIVATE ${PCL_INCLUDE_DIRS})
add_executable(bench_simulate bench_simulate.cpp)
target_link_libraries(bench_simulate PRIVATE semap_simulate benchmark::benchmark)

add_executable(bench_colorize bench_colorize.cpp)
target_link_libraries(bench_colorize PRIVATE semap_colorize semap_simulate benchmark::benchmark)

add_executable(bench_register bench_register.cpp)
target_link_libraries(bench_register PRIVATE semap_register semap_preprocess semap_simulate benchmark::benchmark ${PCL_LIBRARIES} OpenMP::OpenMP_CXX)
target_include_directories(bench_register PRIVATE ${PCL_INCLUDE_DIRS})

if(Open3D_FOUND)
  foreach(bench bench_preprocess bench_simulate bench_register)
    target_link_libraries(${bench} PRIVATE Open3D::Open3D)
    target_compile_definitions(${bench} PRIVATE SEMAP_HAVE_OPEN3D=1)
  endforeach()
endif()

add_executable(bench_register_job bench_register_job.cpp)
target_link_libraries(bench_register_job PRIVATE semap_register benchmark::benchmark ${PCL_LIBRARIES} OpenMP::OpenMP_CXX)
target_include_directories(bench_register_job PRIVATE ${PCL_INCLUDE_DIRS})
if(Open3D_FOUND)
  target_link_libraries(bench_register_job PRIVATE Open3D::Open3D)
  target_compile_definitions(bench_register_job PRIVATE SEMAP_HAVE_OPEN3D=1)
endif()

add_executable(bench_interpretation bench_interpretation.cpp)
target_link_libraries(bench_interpretation PRIVATE semap_fronts benchmark::benchmark ${PCL_LIBRARIES})
target_include_directories(bench_interpretation PRIVATE ${PCL_INCLUDE_DIRS})
if(Open3D_FOUND)
  target_link_libraries(bench_interpretation PRIVATE Open3D::Open3D)
  target_compile_definitions(bench_interpretation PRIVATE SEMAP_HAVE_OPEN3D=1)
endif()

add_executable(bench_interact bench_interact.cpp)
target_link_libraries(bench_interact PRIVATE semap_interact benchmark::benchmark ${PCL_LIBRARIES})
target_include_directories(bench_interact PRIVATE ${PCL_INCLUDE_DIRS})

add_executable(bench_map bench_map.cpp)
target_link_libraries(bench_map PRIVATE semap_export semap_query benchmark::benchmark)

add_executable(bench_octree bench_octree.cpp)
target_link_libraries(bench_octree PRIVATE semap_octree benchmark::benchmark)

add_executable(bench_slam bench_slam.cpp)
target_link_libraries(bench_slam PRIVATE semap_slam benchmark::benchmark ${PCL_LIBRARIES})
target_include_directories(bench_slam PRIVATE ${PCL_INCLUDE_DIRS})

add_executable(bench_import bench_import.cpp)
target_link_libraries(bench_import PRIVATE semap_import benchmark::benchmark ${PCL_LIBRARIES})
target_include_directories(bench_import PRIVATE ${PCL_INCLUDE_DIRS})
