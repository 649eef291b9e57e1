#pragma once
// The HDF5 artifact schemas: for each artifact type, the datasets it must hold with their
// element type and shape. Readers check against these before reading, so a file with a
// missing or misshapen dataset is a one-line input error; docs/artifacts.md documents them.
#include <cstdint>
#include <string>
#include <vector>

namespace semap {

class H5File;

struct DatasetSchema {
  std::string path;                 // "/labels"
  std::string type;                 // "uint32"
  std::vector<std::int64_t> shape;  // -1: any length; equal negative numbers < -1 must agree (-2 = "n")
};

struct ArtifactSchema {
  std::string type;  // "cloud_truth"
  std::int64_t version;
  std::string description;
  std::vector<DatasetSchema> datasets;
};

const std::vector<ArtifactSchema>& artifact_schemas();
const ArtifactSchema* find_artifact_schema(const std::string& type);

// Checks the file's artifact type, schema version and every required dataset; throws
// InputError naming the file and what is wrong.
void check_schema(const H5File& file, const std::string& artifact_type);

}  // namespace semap
