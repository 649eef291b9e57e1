#pragma once
// Expansion of xacro, old and new: the IAS kitchen's un-namespaced <include>, <property> and
// <macro> (2011), and xacro:include, xacro:property (value, default, a block; scope parent or
// global), xacro:macro with params name, name:=default, name:=^, name:=^|default, *block and
// **content, xacro:insert_block, xacro:if and xacro:unless, xacro:arg with its default, and
// $(find pkg), $(arg name), $(env NAME), $(optenv NAME default), $(dirname). Elements are
// evaluated in document order as xacro does, a macro's body in a scope that starts from its
// caller's. ${...} holds Python's expressions over numbers, strings and booleans (arithmetic
// with ** // %, comparisons, and/or/not, `a if c else b`) and math's functions and pi. An
// unbalanced ')' (the IAS model has one) is tolerated and reported; another xacro: element is
// left out with a warning.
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

// An <xacro:if> value as xacro reads it: true, True, 1, false, False, 0; nullopt for anything else.
std::optional<bool> xacro_condition(const std::string& value);

}  // namespace semap::simulate
