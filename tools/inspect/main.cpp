// semap-inspect: what an artifact is, how it was made, and whether it is well formed.
//   semap-inspect FILE...   exit 0 when every file is valid, 2 at the first that is not.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

#include "semap/common/artifacts.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hash.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/pcd_io.hpp"
#include "semap/common/provenance.hpp"

namespace fs = std::filesystem;

namespace {

void print_provenance(const semap::Provenance& p) {
  std::cout << "  artifact: " << p.artifact_type << " (schema " << p.schema_version << ")\n"
            << "  made by: semap-" << p.stage << " " << p.code_version << ", seed " << p.seed << ", threads " << p.threads << "\n"
            << "  config hash: " << p.config_hash << "\n";
  for (const auto& in : p.inputs) std::cout << "  input " << in.name << ": " << in.path << " sha256 " << in.sha256 << "\n";
}

void inspect(const fs::path& path) {
  std::cout << path.string() << "\n";
  if (semap::is_hdf5_path(path)) {
    const semap::H5File file = semap::H5File::open_read(path);
    const auto p = semap::read_provenance(path);
    if (!p) throw semap::InputError(path.string(), "not a semap artifact (no provenance attributes)");
    print_provenance(*p);
    if (semap::find_artifact_schema(p->artifact_type)) semap::check_schema(file, p->artifact_type);
    for (const auto& d : file.datasets()) {
      std::cout << "  dataset " << d.path << " " << d.type << " [";
      for (std::size_t k = 0; k < d.dims.size(); ++k) std::cout << (k ? ", " : "") << d.dims[k];
      std::cout << "]\n";
    }
    return;
  }
  const semap::PointCloud cloud = semap::read_pcd(path);
  std::cout << "  points: " << cloud.size() << " (" << cloud.width << " x " << cloud.height << ")"
            << (cloud.has_rgb() ? ", rgb" : "") << (cloud.has_normals() ? ", normals" : "")
            << (cloud.curvature.empty() ? "" : ", curvature") << (cloud.has_labels() ? ", labels" : "") << "\n";
  if (const auto p = semap::read_provenance(path)) {
    print_provenance(*p);
    if (p->artifact_sha256 != semap::sha256_file(path))
      throw semap::InputError(path.string(), "content does not match the hash in its provenance sidecar");
  } else {
    std::cout << "  no provenance sidecar (not made by semap)\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("semap-inspect: show an artifact's provenance and check that it is well formed", "semap-inspect");
  std::vector<std::string> files;
  app.add_option("files", files, "PCD or HDF5 artifacts")->required();
  CLI11_PARSE(app, argc, argv);
  try {
    for (const auto& f : files) inspect(f);
    return semap::kExitOk;
  } catch (const semap::InputError& e) {
    std::fprintf(stderr, "semap-inspect: error: %s\n", semap::one_line(e.what()).c_str());
    return semap::kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "semap-inspect: internal error: %s\n", semap::one_line(e.what()).c_str());
    return semap::kExitInternal;
  }
}
