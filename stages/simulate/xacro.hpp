#pragma once
// Expansion of the old-style xacro the IAS kitchen model (2011) is written in: un-namespaced
// <include filename="$(find pkg)/..."/>, <property name value/>, <macro name params> with plain
// parameters, and ${expr} arithmetic over numbers and properties (+ - * / parentheses, unary
// minus). An unbalanced ')' (the model has one) is tolerated and reported. Newer, namespaced
// xacro (xacro:macro, xacro:property, xacro:include) is read the same way.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace semap::simulate {

struct XacroResult {
  std::string urdf;                   // the expanded document
  std::vector<std::string> warnings;  // tolerated oddities, with file and expression
};

// `packages` maps a package name to its folder for $(find name); a package not listed is looked
// for among the including file's parent folders (a folder of that name).
// Throws InputError naming the file for a malformed document, an unknown property, a bad
// expression, a missing include, or macro recursion deeper than 100.
XacroResult expand_xacro(const std::filesystem::path& file, const std::map<std::string, std::filesystem::path>& packages = {});

// Where ROS finds package `name`, as rospack does: each folder of ROS_PACKAGE_PATH (':'-separated,
// in order) and the folders below it (4 levels), the first with a package.xml whose <name> is
// `name` (or, without a package.xml, a folder of that name); else the folders above `from`
// with that name (models copied out of their workspace). nullopt when none is.
std::optional<std::filesystem::path> find_ros_package(const std::string& name, const std::filesystem::path& from);

// Evaluates one ${...} body; exposed for tests. `unbalanced` counts tolerated ')'.
std::string evaluate_expression(const std::string& expression, const std::map<std::string, std::string>& scope, int& unbalanced);

}  // namespace semap::simulate
