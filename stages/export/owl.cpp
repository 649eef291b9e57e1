// The map as OWL-DL in RDF/XML with KnowRob's vocabulary, laid out as KnowRob's own semantic
// maps are (the IAS kitchen's ias_semantic_map.owl): individuals with sizes and parts, poses as
// RotationMatrix3D individuals reached through SemanticMapPerception events.
#include <fmt/format.h>

#include <set>

#include "export.hpp"

namespace semap::map_export {
namespace sm = semantic_map;
namespace {

const char* kKnowrob = "http://ias.cs.tum.edu/kb/knowrob.owl#";

std::string number(double v) { return fmt::format("{}", v == 0.0 ? 0.0 : v); }  // no "-0"

struct Writer {
  std::string ns;  // the map's namespace, ending in '#'
  std::string out;
  void individual(const std::string& name, const std::string& cls, const std::string& body) {
    out += fmt::format("    <owl:NamedIndividual rdf:about=\"{}{}\">\n        <rdf:type rdf:resource=\"&knowrob;{}\"/>\n{}    </owl:NamedIndividual>\n\n",
                       ns, name, cls, body);
  }
  std::string ref(const std::string& property, const std::string& name) const {
    return fmt::format("        <knowrob:{} rdf:resource=\"{}{}\"/>\n", property, ns, name);
  }
  static std::string value(const std::string& property, double v) {
    return fmt::format("        <knowrob:{} rdf:datatype=\"&xsd;float\">{}</knowrob:{}>\n", property, number(v), property);
  }
};

}  // namespace

std::string knowrob_class(sm::ObjectType type) { return sm::to_string(type); }

std::string to_owl(const sm::SemanticMap& map, const std::string& map_name) {
  Writer w;
  const std::string base = "http://semap.org/kb/" + map_name + ".owl";
  w.ns = base + "#";
  const std::string timepoint = "timepoint_" + std::to_string(map.timepoint);
  std::string& out = w.out;
  out += "<?xml version=\"1.0\"?>\n\n<!DOCTYPE rdf:RDF [\n"
         "    <!ENTITY owl \"http://www.w3.org/2002/07/owl#\" >\n"
         "    <!ENTITY xsd \"http://www.w3.org/2001/XMLSchema#\" >\n"
         "    <!ENTITY knowrob \"" + std::string(kKnowrob) + "\" >\n"
         "    <!ENTITY rdfs \"http://www.w3.org/2000/01/rdf-schema#\" >\n"
         "    <!ENTITY rdf \"http://www.w3.org/1999/02/22-rdf-syntax-ns#\" >\n]>\n\n";
  out += fmt::format("<rdf:RDF xmlns=\"{}\"\n     xml:base=\"{}\"\n     xmlns:rdfs=\"http://www.w3.org/2000/01/rdf-schema#\"\n"
                     "     xmlns:owl=\"http://www.w3.org/2002/07/owl#\"\n     xmlns:xsd=\"http://www.w3.org/2001/XMLSchema#\"\n"
                     "     xmlns:rdf=\"http://www.w3.org/1999/02/22-rdf-syntax-ns#\"\n     xmlns:knowrob=\"{}\">\n",
                     w.ns, base, kKnowrob);
  out += fmt::format("    <owl:Ontology rdf:about=\"{}\">\n        <owl:imports rdf:resource=\"package://knowrob_common/owl/knowrob.owl\"/>\n    </owl:Ontology>\n\n",
                     base);
  // Declarations, so the file is OWL-DL on its own.
  for (const char* p : {"describedInMap", "eventOccursAt", "hingedTo", "objectActedOn", "properPhysicalParts", "startTime", "parent", "child",
                        "direction"})
    out += fmt::format("    <owl:ObjectProperty rdf:about=\"&knowrob;{}\"/>\n", p);
  for (const char* p : {"depthOfObject", "widthOfObject", "heightOfObject", "radius", "minJointValue", "maxJointValue", "vectorX", "vectorY",
                        "vectorZ", "m00", "m01", "m02", "m03", "m10", "m11", "m12", "m13", "m20", "m21", "m22", "m23", "m30", "m31", "m32", "m33"})
    out += fmt::format("    <owl:DatatypeProperty rdf:about=\"&knowrob;{}\"/>\n", p);
  std::set<std::string> classes = {"SemanticEnvironmentMap", "SemanticMapPerception", "RotationMatrix3D", "TimePoint", "PrismaticJoint",
                                   "HingedJoint", "Vector"};
  for (const auto& c : classes) out += fmt::format("    <owl:Class rdf:about=\"&knowrob;{}\"/>\n", c);
  // The taxonomy the map's types sit in, so a reasoner given this file alone finds a drawer
  // when asked for a StorageConstruct.
  for (const auto& c : sm::class_names()) {
    const std::string parent = sm::superclass(c);
    if (parent.empty())
      out += fmt::format("    <owl:Class rdf:about=\"&knowrob;{}\"/>\n", c);
    else
      out += fmt::format("    <owl:Class rdf:about=\"&knowrob;{}\">\n        <rdfs:subClassOf rdf:resource=\"&knowrob;{}\"/>\n    </owl:Class>\n", c, parent);
  }
  out += "\n";

  w.individual(map_name, "SemanticEnvironmentMap", "");
  w.individual(timepoint, "TimePoint", "");
  int perception = 0, joints[2] = {0, 0}, vectors = 0;
  auto pose = [&](const std::string& name, const Eigen::Matrix4d& m) {
    const std::string matrix = "rotationmatrix3d_" + std::to_string(perception);
    std::string body;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) body += Writer::value(fmt::format("m{}{}", r, c), m(r, c));
    w.individual(matrix, "RotationMatrix3D", body);
    w.individual("SemanticMapPerception_" + std::to_string(perception), "SemanticMapPerception",
                 w.ref("objectActedOn", name) + w.ref("eventOccursAt", matrix) + w.ref("startTime", timepoint));
    ++perception;
  };
  // Joints first get their names, so the objects can list them as parts.
  std::vector<std::string> joint_name(map.objects.size());
  for (std::size_t i = 0; i < map.objects.size(); ++i) {
    const auto& j = map.objects[i].joint;
    if (j.type == sm::JointType::Prismatic) joint_name[i] = "prismatic_joint_" + std::to_string(joints[0]++);
    if (j.type == sm::JointType::Revolute) joint_name[i] = "hinged_joint_" + std::to_string(joints[1]++);
  }
  for (std::size_t i = 0; i < map.objects.size(); ++i) {
    const auto& o = map.objects[i];
    std::string body = Writer::value("depthOfObject", o.extents.x()) + Writer::value("widthOfObject", o.extents.y()) +
                       Writer::value("heightOfObject", o.extents.z());
    if (o.type == sm::ObjectType::ControlKnob) body += Writer::value("radius", o.extents.y() / 2);
    body += w.ref("describedInMap", map_name);
    for (int part : map.parts(int(i))) body += w.ref("properPhysicalParts", map.objects[std::size_t(part)].name);
    if (!joint_name[i].empty()) body += w.ref("properPhysicalParts", joint_name[i]);
    if (o.joint.type == sm::JointType::Revolute && o.parent >= 0) body += w.ref("hingedTo", map.objects[std::size_t(o.parent)].name);
    w.individual(o.name, knowrob_class(o.type), body);
    pose(o.name, o.pose.matrix());
  }
  for (std::size_t i = 0; i < map.objects.size(); ++i) {
    if (joint_name[i].empty()) continue;
    const auto& o = map.objects[i];
    const auto& j = o.joint;
    std::string body = w.ref("parent", o.parent >= 0 ? map.objects[std::size_t(o.parent)].name : map_name) + w.ref("child", o.name) +
                       Writer::value("minJointValue", j.lower) + Writer::value("maxJointValue", j.upper);
    const std::string vector = "vector_" + std::to_string(vectors++);
    body += w.ref("direction", vector);
    w.individual(joint_name[i], j.type == sm::JointType::Prismatic ? "PrismaticJoint" : "HingedJoint", body);
    w.individual(vector, "Vector", Writer::value("vectorX", j.axis.x()) + Writer::value("vectorY", j.axis.y()) + Writer::value("vectorZ", j.axis.z()));
    // The joint's pose: its axis as z, through its origin (the hinge line for doors).
    Eigen::Matrix3d r;
    const Eigen::Vector3d z = j.axis.normalized(), x = z.unitOrthogonal(), y = z.cross(x);
    r << x, y, z;
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = r;
    m.topRightCorner<3, 1>() = j.origin;
    pose(joint_name[i], m);
  }
  out += "</rdf:RDF>\n";
  return out;
}

}  // namespace semap::map_export
