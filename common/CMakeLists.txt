add_library(semap_common STATIC
  src/artifacts.cpp
  src/atomic_file.cpp
  src/config.cpp
  src/error.cpp
  src/geometry.cpp
  src/hash.cpp
  src/hdf5.cpp
  src/image.cpp
  src/log.cpp
  src/memory.cpp
  src/output_target.cpp
  src/pcd_io.cpp
  src/plot.cpp
  src/pointcloud.cpp
  src/progress.cpp
  src/provenance.cpp
  src/raw_scan.cpp
  src/signals.cpp
  src/stage.cpp
  src/subprocess.cpp
  src/threads.cpp
)
target_include_directories(semap_common PUBLIC include PRIVATE ${HDF5_INCLUDE_DIRS} ${LZF_INCLUDE_DIR})
# Only provenance.cpp includes the version, so a new commit recompiles one file, not the library.
add_dependencies(semap_common semap_code_version)
target_include_directories(semap_common PRIVATE ${CMAKE_BINARY_DIR}/generated)
# -Wno-restrict: GCC 12 false positive on string concatenation at -O3 (GCC bug 105329).
target_compile_options(semap_common PRIVATE -Wall -Wextra -Wno-restrict)
target_link_libraries(semap_common
  PUBLIC Eigen3::Eigen TBB::tbb spdlog::spdlog nanoflann::nanoflann
  PRIVATE ${HDF5_LIBRARIES} ${LZF_LIBRARY} tomlplusplus::tomlplusplus CLI11::CLI11 nlohmann_json::nlohmann_json
          OpenSSL::Crypto OpenMP::OpenMP_CXX opencv_core opencv_imgproc opencv_imgcodecs)
