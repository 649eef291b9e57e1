#include "semantic_map.hpp"

#include <array>
#include <map>

#include "semap/common/artifacts.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/raw_scan.hpp"
#include "semap/common/text.hpp"

namespace semap::semantic_map {
namespace {

constexpr std::array kObjectTypes = {"Kitchenette", "Drawer",     "Cupboard",   "Refrigerator", "Oven", "Dishwasher", "Door", "Handle",
                                     "ControlKnob", "CounterTop", "Table",      "Shelf",        "Wall", "Floor",      "Ceiling"};
constexpr std::array kJointTypes = {"none", "fixed", "prismatic", "revolute"};

// One line per object: names and evidence travel as newline-joined attributes.
std::string join_lines(const std::vector<std::string>& lines) {
  std::string out;
  for (std::size_t i = 0; i < lines.size(); ++i) out += (i ? "\n" : "") + lines[i];
  return out;
}

// The taxonomy, each class with its superclass (KnowRob's where it has one).
const std::map<std::string, std::string>& taxonomy() {
  static const std::map<std::string, std::string> t = {
      {"Thing", ""},
      {"FurniturePiece", "Thing"},
      {"Kitchenette", "FurniturePiece"},
      {"StorageConstruct", "FurniturePiece"},
      {"Drawer", "StorageConstruct"},
      {"Cupboard", "StorageConstruct"},
      {"Refrigerator", "Cupboard"},
      {"Oven", "Cupboard"},
      {"Dishwasher", "Cupboard"},
      {"FurniturePart", "Thing"},
      {"Door", "FurniturePart"},
      {"Handle", "FurniturePart"},
      {"ControlKnob", "FurniturePart"},
      {"HorizontalSurface", "Thing"},
      {"CounterTop", "HorizontalSurface"},
      {"Table", "HorizontalSurface"},
      {"Shelf", "HorizontalSurface"},
      {"ConstructionArtifact", "Thing"},
      {"Wall", "ConstructionArtifact"},
      {"Floor", "ConstructionArtifact"},
      {"Ceiling", "ConstructionArtifact"},
  };
  return t;
}

}  // namespace

std::vector<std::string> class_names() {
  std::vector<std::string> out;
  for (const auto& [name, parent] : taxonomy()) out.push_back(name);
  return out;
}

std::string superclass(const std::string& name) {
  const auto it = taxonomy().find(name);
  if (it == taxonomy().end()) {
    std::string known;
    for (const auto& c : class_names()) known += (known.empty() ? "" : ", ") + c;
    throw InputError(name, "not a class of the map's taxonomy (" + known + ")");
  }
  return it->second;
}

std::string to_string(ObjectType type) { return kObjectTypes[std::size_t(type)]; }

ObjectType parse_object_type(const std::string& name) {
  for (std::size_t i = 0; i < kObjectTypes.size(); ++i)
    if (name == kObjectTypes[i]) return ObjectType(i);
  throw InputError(name, "not an object type of the map (Drawer, Cupboard, Door, Handle, CounterTop, ...)");
}

bool is_container(ObjectType type) {
  return type == ObjectType::Drawer || type == ObjectType::Cupboard || type == ObjectType::Refrigerator || type == ObjectType::Oven ||
         type == ObjectType::Dishwasher;
}

bool is_horizontal_surface(ObjectType type) { return type == ObjectType::CounterTop || type == ObjectType::Table || type == ObjectType::Shelf; }

std::string to_string(JointType type) { return kJointTypes[std::size_t(type)]; }

std::vector<int> SemanticMap::parts(int object) const {
  std::vector<int> out;
  for (std::size_t i = 0; i < objects.size(); ++i)
    if (objects[i].parent == object) out.push_back(int(i));
  return out;
}

int SemanticMap::find(const std::string& name) const {
  for (std::size_t i = 0; i < objects.size(); ++i)
    if (objects[i].name == name) return int(i);
  return -1;
}

void write_semantic_map(H5File& file, const SemanticMap& map) {
  const std::uint64_t n = map.objects.size();
  std::vector<std::int32_t> type, parent, joint_type;
  std::vector<double> pose, extents, axis, origin, lower, upper;
  std::vector<std::string> names, evidence, sources;
  for (const auto& o : map.objects) {
    type.push_back(std::int32_t(o.type));
    parent.push_back(o.parent);
    const auto rows = matrix_row_major(o.pose);
    pose.insert(pose.end(), rows.begin(), rows.end());
    extents.insert(extents.end(), {o.extents.x(), o.extents.y(), o.extents.z()});
    joint_type.push_back(std::int32_t(o.joint.type));
    axis.insert(axis.end(), {o.joint.axis.x(), o.joint.axis.y(), o.joint.axis.z()});
    origin.insert(origin.end(), {o.joint.origin.x(), o.joint.origin.y(), o.joint.origin.z()});
    lower.push_back(o.joint.lower);
    upper.push_back(o.joint.upper);
    names.push_back(o.name);
    evidence.push_back(o.evidence);
    sources.push_back(o.joint.source);
  }
  file.write("/type", type, {n});
  file.write("/parent", parent, {n});
  file.write("/pose", pose, {n, 4, 4});
  file.write("/extents", extents, {n, 3});
  file.write("/joint/type", joint_type, {n});
  file.write("/joint/axis", axis, {n, 3});
  file.write("/joint/origin", origin, {n, 3});
  file.write("/joint/lower", lower, {n});
  file.write("/joint/upper", upper, {n});
  file.set_attribute("/type", "names", join_lines({kObjectTypes.begin(), kObjectTypes.end()}));
  file.set_attribute("/", "names", join_lines(names));
  file.set_attribute("/", "evidence", join_lines(evidence));
  file.set_attribute("/joint/type", "sources", join_lines(sources));
  file.set_attribute("/", "missing", join_lines(map.missing));
  file.set_attribute("/", "timepoint", map.timepoint);
}

SemanticMap read_semantic_map(const std::filesystem::path& path) {
  const H5File file = H5File::open_read(path);
  check_schema(file, "map");
  const std::string where = path.string();
  const auto type = file.read<std::int32_t>("/type").data;
  const auto parent = file.read<std::int32_t>("/parent").data;
  const auto pose = file.read<double>("/pose").data;
  const auto extents = file.read<double>("/extents").data;
  const auto joint_type = file.read<std::int32_t>("/joint/type").data;
  const auto axis = file.read<double>("/joint/axis").data;
  const auto origin = file.read<double>("/joint/origin").data;
  const auto lower = file.read<double>("/joint/lower").data;
  const auto upper = file.read<double>("/joint/upper").data;
  const std::size_t n = type.size();
  const auto names = split(file.string_attribute("/", "names"), '\n');
  const auto evidence = split(file.string_attribute("/", "evidence"), '\n');
  const auto sources = split(file.string_attribute("/joint/type", "sources"), '\n');
  if (parent.size() != n || pose.size() != 16 * n || extents.size() != 3 * n || joint_type.size() != n || axis.size() != 3 * n ||
      origin.size() != 3 * n || lower.size() != n || upper.size() != n || (n && (names.size() != n || evidence.size() != n || sources.size() != n)))
    throw InputError(where, "the map's datasets disagree on the number of objects");
  SemanticMap map;
  map.timepoint = file.integer_attribute("/", "timepoint");
  const std::string missing = file.string_attribute("/", "missing");
  if (!missing.empty()) map.missing = split(missing, '\n');
  for (std::size_t i = 0; i < n; ++i) {
    MapObject o;
    if (type[i] < 0 || type[i] >= int(kObjectTypes.size())) throw InputError(where, "object " + std::to_string(i) + " has an unknown type");
    if (joint_type[i] < 0 || joint_type[i] >= int(kJointTypes.size())) throw InputError(where, "object " + std::to_string(i) + " has an unknown joint type");
    if (parent[i] < -1 || parent[i] >= int(n) || parent[i] == int(i)) throw InputError(where, "object " + std::to_string(i) + "'s parent is not an object of the map");
    o.type = ObjectType(type[i]);
    o.parent = parent[i];
    o.name = names[i];
    o.evidence = evidence[i];
    o.pose = rigid_from_row_major({pose.begin() + long(16 * i), pose.begin() + long(16 * i + 16)}, where + " object " + o.name);
    o.extents = {extents[3 * i], extents[3 * i + 1], extents[3 * i + 2]};
    if (!o.extents.allFinite() || o.extents.minCoeff() < 0) throw InputError(where, "object " + o.name + " has negative or non-finite extents");
    o.joint.type = JointType(joint_type[i]);
    o.joint.axis = {axis[3 * i], axis[3 * i + 1], axis[3 * i + 2]};
    o.joint.origin = {origin[3 * i], origin[3 * i + 1], origin[3 * i + 2]};
    o.joint.lower = lower[i];
    o.joint.upper = upper[i];
    o.joint.source = sources[i];
    map.objects.push_back(std::move(o));
  }
  // Parts form a tree: following parents from any object ends at the map.
  for (std::size_t i = 0; i < n; ++i) {
    int at = int(i);
    for (std::size_t steps = 0; at >= 0; ++steps, at = map.objects[std::size_t(at)].parent)
      if (steps > n) throw InputError(where, "object " + map.objects[i].name + " is its own part (a cycle of parents)");
  }
  return map;
}

}  // namespace semap::semantic_map
