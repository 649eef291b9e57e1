add_library(semap_common STATIC
  src/artifacts.cpp
  src/atomic_file.cpp
  src/config.cpp
  src/error.cpp
  src/hash.cpp
  src/hdf5.cpp
  src/log.cpp
  src/pcd_io.cpp
  src/pointcloud.cpp
  src/progress.cpp
  src/provenance.cpp
  src/stage.cpp
  src/subprocess.cpp
  src/threads.cpp
)
target_include_directories(semap_common PUBLIC include PRIVATE ${HDF5_INCLUDE_DIRS} ${LZF_INCLUDE_DIR})
target_compile_definitions(semap_common PRIVATE SEMAP_CODE_VERSION="${SEMAP_CODE_VERSION}")
target_compile_options(semap_common PRIVATE -Wall -Wextra)
target_link_libraries(semap_common
  PUBLIC Eigen3::Eigen TBB::tbb spdlog::spdlog nanoflann::nanoflann
  PRIVATE ${HDF5_LIBRARIES} ${LZF_LIBRARY} tomlplusplus::tomlplusplus CLI11::CLI11 nlohmann_json::nlohmann_json
          OpenSSL::Crypto OpenMP::OpenMP_CXX opencv_core)
