// The config parser (toml++ and semap's checks) on arbitrary bytes, with parameters of every
// type and bounds: InputError or a config.
#include "fuzz_support.hpp"
#include "semap/common/config.hpp"
#include "semap/common/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace semap;
  static const std::vector<ParamSpec> specs = {
      integer_param("count", 10, "points", "an integer", 1, 1000000), real_param("size", 0.05, "m", "a real", 0.0, 10.0),
      bool_param("flag", true, "a boolean"), choice_param("method", "knn", {"knn", "radius"}, "a choice"), choice_param("topic", "/a", {}, "a string")};
  try {
    const Config config = load_config(fuzz::input_file(data, size, ".toml"), "preprocess", specs, {});
    (void)config.canonical_toml();
  } catch (const InputError&) {
  }
  return 0;
}
