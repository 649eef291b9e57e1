// The scene loader (semap's xacro expansion, urdfdom's parser, semap's scene building) on
// arbitrary bytes: InputError or a scene.
#include "fuzz_support.hpp"
#include "semap/common/error.hpp"
#include "urdf_scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    semap::simulate::load_urdf_scene(semap::fuzz::input_file(data, size, ".urdf.xacro"));
  } catch (const semap::InputError&) {
  }
  return 0;
}
