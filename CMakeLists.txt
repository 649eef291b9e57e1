cmake_minimum_required(VERSION 3.25)
# C is enabled because PCL's config pulls VTK, whose MPI dependency needs the C language.
project(semap VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  # Paths under the source tree are hashed relative to it, so a fresh clone in another folder
  # (CI's) still hits the cache of earlier builds.
  set(SEMAP_CCACHE env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR} CCACHE_NOHASHDIR=true ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${SEMAP_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${SEMAP_CCACHE})
endif()

option(SEMAP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SEMAP_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# Hardening (docs/hardening.md): AddressSanitizer + UndefinedBehaviorSanitizer over everything;
# libFuzzer harnesses (clang only) in fuzz/.
option(SEMAP_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(SEMAP_FUZZ "Build the libFuzzer harnesses (CC=clang CXX=clang++)" OFF)
if(SEMAP_SANITIZE OR SEMAP_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SEMAP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SEMAP_FUZZ needs clang (Debian's clang): configure with CC=clang CXX=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Every executable lands in build/bin so the runner finds its stages beside itself.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(octomap REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(nanoflann REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_library(LZF_LIBRARY lzf REQUIRED)
find_path(LZF_INCLUDE_DIR lzf.h PATHS /usr/include/liblzf /usr/include REQUIRED)

# PCL is only found by the targets that need it (benchmarks, peer checks in tests);
# the MPI lookup must come first because of VTK.
macro(semap_find_pcl)
  if(NOT PCL_FOUND)
    find_package(MPI COMPONENTS C)
    find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search filters features registration sample_consensus segmentation)
  endif()
endmacro()

# Code version recorded in every artifact's provenance: `git describe` at every build
# (cmake/code_version.cmake rewrites the header only when it changes).
set(SEMAP_CODE_VERSION_HEADER ${CMAKE_BINARY_DIR}/generated/semap_code_version.h)
add_custom_target(semap_code_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DVERSION=${PROJECT_VERSION} -DOUT=${SEMAP_CODE_VERSION_HEADER}
          -P ${CMAKE_SOURCE_DIR}/cmake/code_version.cmake
  BYPRODUCTS ${SEMAP_CODE_VERSION_HEADER}
  COMMENT "semap code version")

# semap_add_stage(NAME SOURCES...): library semap_<name> from the sources and the thin
# executable semap-<name> from main.cpp in the same folder.
function(semap_add_stage name)
  string(REPLACE "-" "_" lib ${name})
  add_library(semap_${lib} STATIC ${ARGN})
  target_include_directories(semap_${lib} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(semap_${lib} PUBLIC semap_common)
  add_executable(semap-${name} main.cpp)
  target_link_libraries(semap-${name} PRIVATE semap_${lib})
endfunction()

add_subdirectory(common)
add_subdirectory(stages)
add_subdirectory(pipelines)
add_subdirectory(tools)
if(SEMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SEMAP_FUZZ)
  add_subdirectory(fuzz)
endif()
if(SEMAP_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
