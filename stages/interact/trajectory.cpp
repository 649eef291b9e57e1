#include "trajectory.hpp"

#include <fstream>
#include <sstream>
#include <string>

#include "semap/common/artifacts.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"

namespace semap::interact {

std::vector<Eigen::Vector3d> read_trajectory(const std::filesystem::path& path) {
  std::vector<Eigen::Vector3d> out;
  if (path.extension() == ".h5") {
    const H5File file = H5File::open_read(path);
    check_schema(file, "gripper_trajectory");
    const auto positions = file.read<double>("/positions");
    if (positions.dim(1) != 3) throw InputError(path.string(), "/positions is not n x 3");
    for (std::size_t i = 0; i + 3 <= positions.data.size(); i += 3)
      out.emplace_back(positions.data[i], positions.data[i + 1], positions.data[i + 2]);
    return out;
  }
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "cannot be read");
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    std::istringstream fields(line);
    std::string x, y, z, extra;
    fields >> x >> y >> z;
    if (z.empty() || (fields >> extra)) throw InputError(path.string() + ":" + std::to_string(number), "expected three numbers x y z");
    try {
      std::size_t used = 0;
      Eigen::Vector3d p;
      const std::string* parts[3] = {&x, &y, &z};
      for (int k = 0; k < 3; ++k) {
        p[k] = std::stod(*parts[k], &used);
        if (used != parts[k]->size()) throw std::invalid_argument("trailing");
      }
      out.push_back(p);
    } catch (const std::exception&) {
      throw InputError(path.string() + ":" + std::to_string(number), "not a number in \"" + line + "\"");
    }
  }
  return out;
}

}  // namespace semap::interact
