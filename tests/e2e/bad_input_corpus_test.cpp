// The bad-input corpus (docs/hardening.md): every kind of file semap reads, broken in the ways
// files from many sources break, each given to the stage that reads it. Every case: exit code 2,
// one line that names the file, the earlier output untouched and nothing else written beside
// it; the cases whose header declares a huge size run with 1 GB of address space, so a size is
// checked before it is allocated. The inputs the fuzzers found (fuzz/regressions/) are cases too. The corpus is written to build/test-artifacts/bad_inputs/
// (the fuzzers' seeds).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <tuple>

#include "semap/common/hdf5.hpp"
#include "semap/common/image.hpp"
#include "semap/common/pcd_io.hpp"
#include "semap/common/provenance.hpp"
#include "semap/common/raw_scan.hpp"
#include "test_support.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;
using testing::bin;

struct Case {
  std::string name;    // the corpus file's name
  std::string stage;   // the executable that reads it
  std::string port;    // "--in" port, or "config" / "set" for configs
  std::vector<std::string> extra;  // more arguments before --out
  std::string output;  // the stage's output port
  bool limit_memory = false;
};

fs::path corpus_dir() {
  static const fs::path dir = fs::path(SEMAP_BIN_DIR).parent_path() / "test-artifacts/bad_inputs";
  return dir;
}

std::string pcd_header(const std::string& fields, const std::string& sizes, const std::string& types, std::uint64_t width,
                       std::uint64_t height, std::uint64_t points, const std::string& data) {
  std::string counts;
  for (std::size_t i = 0, n = std::count(fields.begin(), fields.end(), ' ') + 1; i < n; ++i) counts += i ? " 1" : "1";
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " + sizes + "\nTYPE " + types + "\nCOUNT " + counts +
         "\nWIDTH " + std::to_string(width) + "\nHEIGHT " + std::to_string(height) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(points) +
         "\nDATA " + data + "\n";
}

PointCloud small_cloud() {
  PointCloud c;
  for (int i = 0; i < 50; ++i) c.points.push_back({float(i % 7) * 0.1f, float(i % 5) * 0.1f, 1.0f + 0.01f * float(i)});
  c.width = std::uint32_t(c.points.size());
  return c;
}

RawScan small_scan() {
  RawScan s;
  RawSweep sweep;
  sweep.points = small_cloud().points;
  sweep.sensor_origin = {0, 0, 1.2f};
  s.sweeps.push_back(sweep);
  RawImage image;
  image.width = 8;
  image.height = 6;
  image.fx = image.fy = 5;
  image.cx = 4;
  image.cy = 3;
  image.png = encode_png(blank_image(8, 6, 0x808080));
  s.images.push_back(image);
  return s;
}

Provenance provenance(const std::string& type, std::int64_t version = 1) {
  Provenance p;
  p.artifact_type = type;
  p.schema_version = version;
  return p;
}

// A raw scan file, changed by `edit` before provenance is added.
void write_scan(const fs::path& path, const RawScan& scan, const std::function<void(H5File&)>& edit = {}, const Provenance& p = provenance("raw_scan")) {
  H5File file = H5File::create(path);
  write_raw_scan(file, scan);
  if (edit) edit(file);
  write_provenance(file, p);
  file.close();
}

// Writes every corpus file; returns the cases.
std::vector<Case> write_corpus(const fs::path& d) {
  std::vector<Case> cases;
  auto text = [&](const std::string& name, const std::string& bytes) { testing::write_text(d / name, bytes); };
  auto pcd_case = [&](const std::string& name, const std::string& bytes, bool limit = false) {
    text(name, bytes);
    cases.push_back({name, "semap-preprocess", "cloud", {}, "cloud", limit});
  };

  // PCD: every encoding cut short or corrupted, headers that lie, wrong sizes, no usable points.
  const PointCloud cloud = small_cloud();
  text("valid.pcd", encode_pcd(cloud, PcdFormat::Binary));  // not a case: the input beside a bad config
  for (const auto format : {PcdFormat::Ascii, PcdFormat::Binary, PcdFormat::BinaryCompressed}) {
    const std::string bytes = encode_pcd(cloud, format);
    pcd_case("truncated_" + testing::format_name(format) + ".pcd", bytes.substr(0, bytes.size() - 40));
  }
  {
    std::string bytes = encode_pcd(cloud, PcdFormat::BinaryCompressed);
    for (std::size_t i = bytes.find("DATA binary_compressed\n") + 31; i < bytes.size(); i += 3) bytes[i] = char(0xff);
    pcd_case("corrupted_binary_compressed.pcd", bytes);
  }
  pcd_case("points_more_than_data_binary.pcd", pcd_header("x y z", "4 4 4", "F F F", 1000, 1, 1000, "binary") + std::string(12 * 10, '\0'));
  pcd_case("points_unlike_width_height.pcd", pcd_header("x y z", "4 4 4", "F F F", 10, 1, 1000, "ascii") + "1 2 3\n");
  pcd_case("hundred_million_points.pcd", pcd_header("x y z", "4 4 4", "F F F", 100000000, 1, 100000000, "binary") + std::string(1200, '\0'), true);
  pcd_case("hundred_million_points_compressed.pcd",
           pcd_header("x y z", "4 4 4", "F F F", 100000000, 1, 100000000, "binary_compressed") + std::string("\x10\x00\x00\x00\x00\xe1\xf5\x05", 8) +
               std::string(16, 'a'),
           true);
  pcd_case("float_of_three_bytes.pcd", pcd_header("x y z", "3 3 3", "F F F", 1, 1, 1, "ascii") + "1 2 3\n");
  pcd_case("sizes_fewer_than_fields.pcd", pcd_header("x y z", "4 4", "F F F", 1, 1, 1, "ascii") + "1 2 3\n");
  pcd_case("ascii_word_for_number.pcd", pcd_header("x y z", "4 4 4", "F F F", 2, 1, 2, "ascii") + "1 2 3\n1 two 3\n");
  {
    std::string nan_points, inf_points;
    for (int i = 0; i < 20; ++i) nan_points += "nan nan nan\n", inf_points += "inf 1 -inf\n";
    pcd_case("all_nan.pcd", pcd_header("x y z", "4 4 4", "F F F", 20, 1, 20, "ascii") + nan_points);
    pcd_case("all_infinite.pcd", pcd_header("x y z", "4 4 4", "F F F", 20, 1, 20, "ascii") + inf_points);
  }
  pcd_case("zero_points.pcd", pcd_header("x y z", "4 4 4", "F F F", 0, 1, 0, "ascii"));
  pcd_case("no_xyz_fields.pcd", pcd_header("a b c", "4 4 4", "F F F", 1, 1, 1, "ascii") + "1 2 3\n");
  pcd_case("unknown_data_encoding.pcd", pcd_header("x y z", "4 4 4", "F F F", 1, 1, 1, "zipped") + "1 2 3\n");
  pcd_case("not_a_pcd.pcd", "this is a shopping list, not a point cloud\n");
  pcd_case("empty.pcd", "");
  pcd_case("negative_width.pcd", pcd_header("x y z", "4 4 4", "F F F", 1, 1, 1, "ascii").replace(
                                     pcd_header("x y z", "4 4 4", "F F F", 1, 1, 1, "ascii").find("WIDTH 1"), 7, "WIDTH -1") + "1 2 3\n");

  // Headers whose sizes wrap in 64 bits (2^31 x 2^31 points of 12 bytes), duplicate fields, a
  // zero orientation, one finite point among NaNs; the size bombs also through semap-import.
  for (const auto format : {"ascii", "binary", "binary_compressed"}) {
    const std::string name = std::string("size_product_wraps_") + format + ".pcd";
    pcd_case(name, pcd_header("x y z", "4 4 4", "F F F", 2147483648ull, 2147483648ull, 4611686018427387904ull, format) + std::string(64, '\0'), true);
    cases.push_back({name, "semap-import", "clouds", {}, "dataset", true});
  }
  pcd_case("duplicate_fields.pcd", pcd_header("x y z x", "4 4 4 4", "F F F F", 1, 1, 1, "ascii") + "1 2 3 4\n");
  {
    std::string zero = pcd_header("x y z", "4 4 4", "F F F", 1, 1, 1, "ascii") + "1 2 3\n";
    zero.replace(zero.find("VIEWPOINT 0 0 0 1 0 0 0"), 23, "VIEWPOINT 0 0 0 0 0 0 0");
    pcd_case("zero_viewpoint_quaternion.pcd", zero);
    std::string lone = pcd_header("x y z", "4 4 4", "F F F", 21, 1, 21, "ascii");
    for (int i = 0; i < 20; ++i) lone += "nan nan nan\n";
    pcd_case("one_finite_point.pcd", lone + "1 2 3\n");
  }

  // HDF5 raw scans (read by colorize): not HDF5, cut, datasets missing, misshapen, mistyped,
  // a newer schema, another artifact, NaN odometry, an image unlike its header, a broken PNG.
  auto scan_case = [&](const std::string& name, bool limit = false) { cases.push_back({name, "semap-colorize", "scan", {}, "cloud", limit}); };
  text("not_hdf5.h5", "HDF5? no.\n");
  scan_case("not_hdf5.h5");
  write_scan(d / "whole.h5", small_scan());
  {
    const std::string whole = testing::read_text(d / "whole.h5");
    text("truncated.h5", whole.substr(0, whole.size() / 2));
    scan_case("truncated.h5");
  }
  // A raw scan of one point written by hand: `body` writes /odometry and /sweeps/0/points.
  auto bare_scan = [&](const std::string& name, const std::function<void(H5File&)>& body) {
    H5File file = H5File::create(d / name);
    body(file);
    file.write<float>("/sweeps/0/sensor_origin", {0, 0, 1}, {3});
    file.write<double>("/sweeps/0/base_from_sweep", matrix_row_major(Eigen::Isometry3d::Identity()), {4, 4});
    write_provenance(file, provenance("raw_scan"));
    file.close();
    scan_case(name);
  };
  bare_scan("missing_odometry.h5", [](H5File& f) { f.write<float>("/sweeps/0/points", {1, 2, 3}, {1, 3}); });
  bare_scan("odometry_of_two.h5", [](H5File& f) {
    f.write<double>("/odometry", {0, 0}, {2});
    f.write<float>("/sweeps/0/points", {1, 2, 3}, {1, 3});
  });
  bare_scan("points_as_integers.h5", [](H5File& f) {
    f.write<double>("/odometry", {0, 0, 0}, {3});
    f.write<std::int32_t>("/sweeps/0/points", {1, 2, 3}, {1, 3});
  });
  write_scan(d / "newer_schema.h5", small_scan(), {}, provenance("raw_scan", 99));
  scan_case("newer_schema.h5");
  write_scan(d / "another_artifact.h5", small_scan(), {}, provenance("scan_truth"));
  scan_case("another_artifact.h5");
  {
    RawScan s = small_scan();
    s.odometry_x = std::nan("");
    write_scan(d / "nan_odometry.h5", s);
    scan_case("nan_odometry.h5");
  }
  {
    RawScan s = small_scan();
    s.images[0].png = encode_png(blank_image(4, 6, 0x808080));  // the header says 8 x 6
    write_scan(d / "image_of_the_wrong_size.h5", s);
    scan_case("image_of_the_wrong_size.h5");
  }
  {
    RawScan s = small_scan();
    s.images[0].png = {0x89, 'P', 'N', 'G', 1, 2, 3};
    write_scan(d / "broken_png.h5", s);
    scan_case("broken_png.h5");
  }
  {
    // A PNG whose header claims 30000 x 30000 pixels (2.7 GB decoded) in 33 bytes.
    RawScan s = small_scan();
    std::vector<std::uint8_t> png = encode_png(blank_image(8, 6, 0x808080));
    for (int at : {16, 20}) png[at] = 0, png[at + 1] = 0, png[at + 2] = 0x75, png[at + 3] = 0x30;
    s.images[0].png = png;
    write_scan(d / "png_claims_30000_pixels.h5", s);
    scan_case("png_claims_30000_pixels.h5", true);
  }
  {
    RawScan s = small_scan();
    s.sweeps[0].base_from_sweep.matrix()(0, 0) = 3;  // not a rotation
    write_scan(d / "sweep_not_rigid.h5", s);
    scan_case("sweep_not_rigid.h5");
  }

  // A laser centre that is not a number, focal lengths of NaN and 1e-300, odometry 1e30 away.
  {
    RawScan s = small_scan();
    s.sweeps[0].sensor_origin.x() = std::nanf("");
    write_scan(d / "nan_laser_origin.h5", s);
    scan_case("nan_laser_origin.h5");
    for (const auto& [name, fx] : {std::pair{"focal_length_nan.h5", std::nan("")}, {"focal_length_tiny.h5", 1e-300}}) {
      RawScan t = small_scan();
      t.images[0].fx = fx;
      write_scan(d / name, t);
      scan_case(name);
    }
    RawScan far = small_scan();
    far.odometry_x = 1e30;
    write_scan(d / "odometry_far_away.h5", far);
    scan_case("odometry_far_away.h5");
  }
  // Registered poses (read by octree): 2 km away (beyond a 5 cm octree's 1638 m) and 1e30 m.
  fs::create_directories(d / "octree_dataset/scans");
  write_scan(d / "octree_dataset/scans/scan_000.h5", small_scan());
  for (const auto& [name, x] : {std::pair{"poses_2km_away.h5", 2000.0}, {"poses_1e30_away.h5", 1e30}}) {
    H5File file = H5File::create(d / name);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation().x() = x;
    file.write<double>("/map_from_scan", matrix_row_major(pose), {1, 4, 4});
    file.set_attribute("/map_from_scan", "scans", std::string("scan_000"));
    file.write<std::int32_t>("/registered", {1}, {1});
    write_provenance(file, provenance("poses"));
    file.close();
    cases.push_back({name, "semap-octree", "poses", {"--in", "dataset=" + (d / "octree_dataset").string()}, "octree"});
  }

  // Configs (read by preprocess and octree): unknown keys and sections, wrong types, negative
  // sizes, absurd resolutions, broken TOML, a key given twice.
  auto config_case = [&](const std::string& name, const std::string& body, const std::string& stage = "semap-preprocess") {
    text(name, body);
    cases.push_back({name, stage, "config", {}, stage == "semap-octree" ? "octree" : "cloud"});
  };
  config_case("unknown_key.toml", "[preprocess]\nnormal_kk = 20\n");
  config_case("unknown_section.toml", "[preprocesss]\nnormal_k = 20\n");
  config_case("wrong_type.toml", "[preprocess]\nnormal_k = \"twenty\"\n");
  config_case("negative_size.toml", "[preprocess]\nvoxel_size = -0.05\n");
  config_case("absurd_resolution.toml", "[octree]\nresolution = 1e-9\n", "semap-octree");
  config_case("broken_toml.toml", "[preprocess\nnormal_k = 20\n");
  config_case("key_twice.toml", "[preprocess]\nnormal_k = 20\nnormal_k = 30\n");
  config_case("key_outside_section.toml", "normal_k = 20\n");

  // Scenes (read by simulate): cycles, unknown joint types, missing meshes, links missing, not XML.
  auto scene_case = [&](const std::string& name, const std::string& body) {
    text(name, body);
    cases.push_back({name, "semap-simulate", "scene", {}, "dataset"});
  };
  const std::string box = "<visual><geometry><box size=\"1 1 1\"/></geometry></visual>";
  scene_case("joint_cycle.urdf", "<robot name=\"r\"><link name=\"a\">" + box + "</link><link name=\"b\">" + box +
                                     "</link><joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>"
                                     "<joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint></robot>");
  scene_case("unknown_joint_type.urdf", "<robot name=\"r\"><link name=\"a\">" + box + "</link><link name=\"b\">" + box +
                                            "</link><joint name=\"j\" type=\"telescopic\"><parent link=\"a\"/><child link=\"b\"/></joint></robot>");
  scene_case("missing_mesh.urdf", "<robot name=\"r\"><link name=\"a\"><visual><geometry><mesh filename=\"no_such_mesh.stl\"/></geometry></visual></link></robot>");
  scene_case("joint_to_missing_link.urdf", "<robot name=\"r\"><link name=\"a\">" + box +
                                               "</link><joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"ghost\"/></joint></robot>");
  scene_case("not_xml.urdf", "<robot name=\"r\"><link name=\"a\">");
  scene_case("missing_include.urdf.xacro",
             "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\"><xacro:include filename=\"no_such_file.xacro\"/><link name=\"a\"/></robot>");

  // Shapes that are NaN, zero or negative; limits upside down; xacro that doubles at every level.
  const std::string two_links = "</link><joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint></robot>";
  for (const auto& [name, size] : {std::pair{"nan_box.urdf", "nan 1 1"}, {"zero_box.urdf", "0 1 1"}, {"negative_box.urdf", "1 -0.5 1"}})
    scene_case(name, "<robot name=\"r\"><link name=\"a\">" + box + "</link><link name=\"b\"><visual><geometry><box size=\"" + size +
                         "\"/></geometry></visual>" + two_links);
  scene_case("inverted_limits.urdf", "<robot name=\"r\"><link name=\"a\">" + box + "</link><link name=\"b\">" + box +
                                         "</link><joint name=\"drawer\" type=\"prismatic\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"1 0 0\"/>"
                                         "<limit lower=\"0.5\" upper=\"0.1\" effort=\"1\" velocity=\"1\"/></joint></robot>");
  {
    std::string properties = "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\"><xacro:property name=\"p0\" value=\"ab\"/>";
    std::string macros = "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\"><xacro:macro name=\"m0\" params=\"\"><link name=\"l\"/></xacro:macro>";
    for (int level = 1; level <= 40; ++level) {
      const std::string prev = std::to_string(level - 1), here = std::to_string(level);
      properties += "<xacro:property name=\"p" + here + "\" value=\"${p" + prev + "}${p" + prev + "}\"/>";
      macros += "<xacro:macro name=\"m" + here + "\" params=\"\"><xacro:m" + prev + "/><xacro:m" + prev + "/></xacro:macro>";
    }
    scene_case("xacro_property_doubling.urdf.xacro", properties + "<link name=\"${p40}\"/></robot>");
    scene_case("xacro_macro_doubling.urdf.xacro", macros + "<xacro:m40/></robot>");
    cases[cases.size() - 2].limit_memory = cases.back().limit_memory = true;
  }

  // ROS bags (read by import): not a bag, cut short, bit-flipped (plain and LZ4 chunks).
  text("not_a_bag.bag", "#ROSBAG V2.0\nthis is no bag\n");
  cases.push_back({"not_a_bag.bag", "semap-import", "bag", {}, "dataset"});
  for (const std::string kind : {"wall", "wall_lz4"}) {
    const fs::path whole = d / (kind + "_whole.bag");
    const auto made = testing::run({"/usr/bin/python3", (testing::source_dir() / "tests/support/make_bags.py").string(), kind, whole.string()});
    if (made.exit_code != 0) ADD_FAILURE() << "make_bags.py " << kind << ": " << made.stderr_text;
    const std::string bytes = testing::read_text(whole);
    text(kind + "_cut.bag", bytes.substr(0, bytes.size() * 3 / 5));
    std::string flipped = bytes;
    for (std::size_t i = 4096; i < flipped.size(); i += 97) flipped[i] = char(flipped[i] ^ 0x5a);
    text(kind + "_bit_flipped.bag", flipped);
    for (const std::string bad : {kind + "_cut.bag", kind + "_bit_flipped.bag"})
      cases.push_back({bad, "semap-import", "bag",
                       {"--set", "import.points=laser_scans", "--set", "import.image_topic=/prosilica/image_rect_color", "--set", "import.pose_topic=/amcl_pose"},
                       "dataset", true});
  }

  // Text inputs: a poses file with NaN (simulate), a trajectory with NaN (slam's drive).
  text("poses_with_nan.txt", "1.0 1.0 0\nnan 2.0 90\n");
  cases.push_back({"poses_with_nan.txt", "semap-simulate", "poses", {"--config", (testing::source_dir() / "configs/datasets/kitchen-small.toml").string()}, "dataset"});
  {
    H5File file = H5File::create(d / "drive_with_nan.h5");
    file.write<double>("/odometry", {0, 0, 0, std::nan(""), 0, 0}, {2, 3});
    file.write<float>("/ranges", {1, 1, 1, 1}, {2, 2});
    file.set_attribute("/ranges", "angle_min_rad", -1.0);
    file.set_attribute("/ranges", "angle_increment_rad", 1.0);
    file.set_attribute("/ranges", "range_max_m", 30.0);
    file.write<std::int64_t>("/scan_sample", {0}, {1});
    file.write<double>("/laser_in_base", {0, 0, 0.3}, {3});
    write_provenance(file, provenance("laser_path"));
    file.close();
    fs::create_directories(d / "drive_with_nan");
    fs::copy_file(d / "drive_with_nan.h5", d / "drive_with_nan/path.h5", fs::copy_options::overwrite_existing);
    cases.push_back({"drive_with_nan/path.h5", "semap-slam", "dataset", {}, "poses"});
  }
  // What the fuzzers found (fuzz/regressions/): kept as cases of the stage that reads them.
  for (const auto& [kind, stage, port, output] : {std::tuple{"hdf5", "semap-colorize", "scan", "cloud"}, {"urdf", "semap-simulate", "scene", "dataset"},
                                                  {"bag", "semap-import", "bag", "dataset"}}) {
    const fs::path folder = testing::source_dir() / "fuzz/regressions" / kind;
    if (!fs::exists(folder)) continue;
    for (const auto& entry : fs::directory_iterator(folder)) {
      const std::string extension = std::string(kind) == "hdf5" ? "h5" : kind;
      const std::string name = "fuzz_" + entry.path().filename().string() + "." + extension;
      fs::copy_file(entry.path(), d / name, fs::copy_options::overwrite_existing);
      cases.push_back({name, stage, port, {}, output, true});
    }
  }
  return cases;
}

TEST(BadInputCorpus, EveryCaseExitsTwoWithOneLineNamingTheFileAndWritesNothing) {
  const fs::path d = corpus_dir();
  fs::remove_all(d);
  fs::create_directories(d);
  const auto cases = write_corpus(d);
  EXPECT_GE(cases.size(), 70u);
  const fs::path out_dir = fs::path(SEMAP_TEST_TMP) / "bad_input_outputs";
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    if (c.limit_memory && testing::kAddressSanitizer) continue;  // run under ulimit -v: left to the normal build
    fs::remove_all(out_dir);
    fs::create_directories(out_dir);
    // An earlier output in place: it must survive the failed run byte for byte. A dataset is a
    // folder output: the earlier one is a folder semap wrote (its provenance lists its file).
    const fs::path output = out_dir / ("earlier_" + c.output);
    const bool folder = c.output == "dataset";
    const fs::path earlier = folder ? output / "earlier.txt" : output;
    testing::write_text(earlier, "earlier output");
    if (folder) {
      Provenance p = provenance("dataset");
      p.files = {"earlier.txt"};
      testing::write_text(output / "provenance.toml", encode_sidecar(p));
    }
    const fs::path file = d / c.name;
    std::vector<std::string> argv = {bin(c.stage).string()};
    argv.insert(argv.end(), c.extra.begin(), c.extra.end());
    if (c.port == "config") {
      argv.insert(argv.end(), {"--config", file.string()});
      // The stage's required input: a valid one, so the config is what fails.
      if (c.stage == "semap-octree") argv.insert(argv.end(), {"--in", "dataset=" + d.string(), "--in", "poses=" + (d / "whole.h5").string()});
      else argv.insert(argv.end(), {"--in", "cloud=" + (d / "valid.pcd").string()});
    } else {
      argv.insert(argv.end(), {"--in", c.port + "=" + file.string()});
    }
    argv.insert(argv.end(), {"--out", c.output + "=" + output.string()});
    if (c.stage == "semap-octree") argv.insert(argv.end(), {"--out", "labels=" + (out_dir / "labels.h5").string()});
    if (c.limit_memory) {
      std::vector<std::string> limited = {"/bin/bash", "-c", "ulimit -v 1000000; exec \"$@\"", "bash"};
      limited.insert(limited.end(), argv.begin(), argv.end());
      argv = limited;
    }
    const auto r = testing::run(argv);
    EXPECT_EQ(r.exit_code, 2) << r.stderr_text;
    EXPECT_EQ(testing::count_lines(r.stderr_text), 1u) << r.stderr_text;
    EXPECT_NE(r.stderr_text.find(fs::path(c.name).filename().string()), std::string::npos) << r.stderr_text;
    EXPECT_EQ(testing::read_text(earlier), "earlier output");
    std::size_t files = 0;
    for (const auto& entry : fs::directory_iterator(out_dir)) files += entry.path() != output;
    EXPECT_EQ(files, 0u) << "something was written beside the output";
  }
}

}  // namespace
}  // namespace semap
