include(GoogleTest)
find_package(tinyxml2 REQUIRED)  # the unit tests read a real URDF as XML
find_package(GTest REQUIRED)

add_library(semap_test_support STATIC support/test_support.cpp)
target_include_directories(semap_test_support PUBLIC support)
target_link_libraries(semap_test_support PUBLIC semap_common GTest::gtest)
target_compile_definitions(semap_test_support PUBLIC
  SEMAP_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  SEMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SEMAP_TEST_TMP="${CMAKE_BINARY_DIR}/test-tmp")

# A test's time limit: the whole-job tests take about three times as long under the sanitizers.
if(SEMAP_SANITIZE)
  set(SEMAP_TEST_TIMEOUT 1500)
else()
  set(SEMAP_TEST_TIMEOUT 300)
endif()

# semap_add_test(NAME SOURCES... [LIBS libs...])
function(semap_add_test name)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE semap_test_support GTest::gtest_main ${T_LIBS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${SEMAP_TEST_TIMEOUT})
endfunction()

semap_add_test(unit_tests
  unit/config_test.cpp
  unit/pcd_io_test.cpp
  unit/hdf5_test.cpp
  unit/preprocess_test.cpp
  unit/pipeline_test.cpp
  unit/simulate_test.cpp
  unit/urdf_scene_test.cpp
  unit/episodes_test.cpp
  unit/colorize_test.cpp
  unit/planar_icp_test.cpp
  unit/pose_graph_test.cpp
  unit/interpretation_test.cpp
  unit/front_texture_test.cpp
  unit/camera_fixtures_test.cpp
  unit/planes_test.cpp
  unit/articulation_test.cpp
  unit/map_test.cpp
  unit/octree_test.cpp
  unit/nbv_test.cpp
  unit/explore_test.cpp
  unit/surfaces_test.cpp
  unit/slam_test.cpp
  unit/report_test.cpp
  LIBS semap_preprocess semap_generate_cloud semap_runner semap_simulate semap_colorize semap_register semap_fronts semap_interact semap_export semap_query
       semap_octree semap_nbv semap_explore semap_surfaces semap_slam semap_evaluate tinyxml2::tinyxml2)

# PCL reads what semap writes and semap reads what PCL writes (PCL only in this file).
semap_find_pcl()
semap_add_test(pcl_compat_tests unit/pcl_compat_test.cpp LIBS semap_preprocess semap_generate_cloud ${PCL_LIBRARIES})
target_include_directories(pcl_compat_tests PRIVATE ${PCL_INCLUDE_DIRS})

# End-to-end: the executables as a user runs them.
semap_add_test(e2e_tests
  e2e/stage_contract_test.cpp
  e2e/kill_test.cpp
  e2e/runner_test.cpp
  e2e/real_data_test.cpp
  e2e/simulate_e2e_test.cpp
  e2e/colorize_e2e_test.cpp
  e2e/register_e2e_test.cpp
  e2e/interpretation_e2e_test.cpp
  e2e/interact_e2e_test.cpp
  e2e/map_e2e_test.cpp
  e2e/explore_e2e_test.cpp
  e2e/import_e2e_test.cpp
  e2e/bad_input_corpus_test.cpp
  e2e/resume_determinism_test.cpp
  e2e/memory_budget_test.cpp
  e2e/hostile_input_test.cpp
  e2e/urdf_scene_e2e_test.cpp
  LIBS semap_fronts semap_octree nlohmann_json::nlohmann_json)
add_dependencies(e2e_tests semap-preprocess semap-generate-cloud semap-simulate semap-colorize semap-register semap-run semap-inspect
  semap-planes semap-fixtures semap-fronts semap-evaluate semap-interact semap-map semap-export semap-query semap-octree semap-nbv semap-explore semap-surfaces semap-slam semap-import)
