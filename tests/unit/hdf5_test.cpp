// The HDF5 layer: round trips, one-line errors naming file and object, byte-identical files,
// and schema checks.
#include <gtest/gtest.h>

#include "semap/common/artifacts.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/provenance.hpp"
#include "test_support.hpp"

namespace semap {
namespace {

class Hdf5Test : public testing::TempDirTest {};

TEST_F(Hdf5Test, RoundTripsTypesShapesAndAttributes) {
  const auto path = dir / "a.h5";
  {
    H5File f = H5File::create(path);
    f.write<float>("/x/points", {1, 2, 3, 4, 5, 6}, {2, 3});
    f.write<std::uint32_t>("/labels", {7, 8}, {2});
    f.write<double>("/empty", {}, {0});
    f.set_attribute("/", "name", std::string("kitchen"));
    f.set_attribute("/x", "count", std::int64_t(-5));
    f.set_attribute("/x/points", "scale", 0.25);
    f.close();
  }
  const H5File f = H5File::open_read(path);
  const auto points = f.read<float>("/x/points");
  EXPECT_EQ(points.dims, (std::vector<std::uint64_t>{2, 3}));
  EXPECT_EQ(points.data, (std::vector<float>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(f.read<std::uint32_t>("/labels").data, (std::vector<std::uint32_t>{7, 8}));
  EXPECT_TRUE(f.read<double>("/empty").data.empty());
  EXPECT_EQ(f.string_attribute("/", "name"), "kitchen");
  EXPECT_EQ(f.integer_attribute("/x", "count"), -5);
  EXPECT_DOUBLE_EQ(f.real_attribute("/x/points", "scale"), 0.25);
  EXPECT_EQ(f.list("/"), (std::vector<std::string>{"empty", "labels", "x"}));
  EXPECT_EQ(f.datasets().size(), 3u);
}

TEST_F(Hdf5Test, MissingDatasetAndWrongTypeNameFileAndObject) {
  const auto path = dir / "a.h5";
  {
    H5File f = H5File::create(path);
    f.write<float>("/values", {1}, {1});
    f.close();
  }
  const H5File f = H5File::open_read(path);
  try {
    f.read<float>("/scans/0/points");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), path.string() + ": missing dataset /scans/0/points");
  }
  try {
    f.read<double>("/values");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not of type float64"), std::string::npos);
  }
}

TEST_F(Hdf5Test, NotHdf5OrTruncatedIsAnInputError) {
  testing::write_text(dir / "text.h5", "hello");
  EXPECT_THROW(H5File::open_read(dir / "text.h5"), InputError);
  {
    H5File f = H5File::create(dir / "full.h5");
    f.write<float>("/values", std::vector<float>(10000, 1.f), {10000});
    f.close();
  }
  const std::string bytes = testing::read_text(dir / "full.h5");
  testing::write_text(dir / "cut.h5", bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(
      {
        const H5File f = H5File::open_read(dir / "cut.h5");
        f.read<float>("/values");
      },
      InputError);
}

TEST_F(Hdf5Test, EqualContentGivesByteIdenticalFiles) {
  for (const char* name : {"a.h5", "b.h5"}) {
    H5File f = H5File::create(dir / name);
    f.write<float>("/g/values", {1, 2, 3}, {3});
    f.set_attribute("/", "artifact_type", std::string("x"));
    f.close();
  }
  EXPECT_EQ(testing::read_text(dir / "a.h5"), testing::read_text(dir / "b.h5"));
}

TEST_F(Hdf5Test, SchemaCheckFindsMissingAndMisshapenDatasetsAndNewerVersions) {
  auto make = [&](const std::string& name, bool with_normals, std::uint64_t normal_rows, std::int64_t version) {
    H5File f = H5File::create(dir / name);
    f.write<std::uint32_t>("/labels", {1, 2}, {2});
    if (with_normals) f.write<float>("/normals", std::vector<float>(normal_rows * 3, 0.f), {normal_rows, 3});
    Provenance p;
    p.artifact_type = "cloud_truth";
    p.schema_version = version;
    write_provenance(f, p);
    f.close();
    return H5File::open_read(dir / name);
  };
  EXPECT_NO_THROW(check_schema(make("ok.h5", true, 2, 1), "cloud_truth"));
  auto message = [](const H5File& f) {
    try {
      check_schema(f, "cloud_truth");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(make("missing.h5", false, 0, 1)).find("missing dataset /normals"), std::string::npos);
  EXPECT_NE(message(make("short.h5", true, 3, 1)).find("has 3 entries where the other datasets have 2"), std::string::npos);
  EXPECT_NE(message(make("newer.h5", true, 2, 2)).find("newer than this build reads"), std::string::npos);
}

}  // namespace
}  // namespace semap
