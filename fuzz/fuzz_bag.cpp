// The ROS bag importer on arbitrary bytes: InputError or scans, nothing else (a corrupt chunk,
// a bit-flipped record, a lying length). The last byte's lowest bit chooses PointCloud2 sweeps
// or LaserScan lines, so both readers are reached and a finding replays as the bag it is. Seeds: the corpus's bags
// (make_bags.py's, cut and bit-flipped) and the simulator's.
#include "bag_import.hpp"
#include "fuzz_support.hpp"
#include "semap/common/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  semap::bag::BagImportOptions options;
  if (data[size - 1] & 1) {
    options.points = semap::bag::PointSource::LaserScans;
    options.layout.image_topic = "/prosilica/image_rect_color";
    options.pose_topic = "/amcl_pose";
  }
  try {
    semap::bag::import_bag(semap::fuzz::input_file(data, size, ".bag"), options);
  } catch (const semap::InputError&) {
  }
  return 0;
}
