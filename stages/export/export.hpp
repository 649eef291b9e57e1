#pragma once
// The semantic map in the formats other tools read (Blodow et al. VI): OWL-DL as RDF/XML in
// KnowRob's vocabulary, URDF for simulators, JSON for everything else.
#include <string>

#include "semantic_map.hpp"

namespace semap::map_export {

// RDF/XML: one SemanticEnvironmentMap; per object an individual of its KnowRob class with
// depthOfObject, widthOfObject, heightOfObject and properPhysicalParts; its pose as a
// RotationMatrix3D through a SemanticMapPerception at timepoint_<seconds>; drawers' and doors'
// joints as PrismaticJoint and HingedJoint individuals with limits, direction and their parent
// and child; doors hingedTo their container. `map_name` names the ontology (letters, digits, _).
std::string to_owl(const semantic_map::SemanticMap& map, const std::string& map_name);

// URDF: a root link "map"; per object a link with its box (visual and collision) and a joint
// to its parent's link: fixed, or prismatic and revolute with their axes and limits, so a
// simulator opens the drawers and doors. Joint frames sit on the hinge (revolute) or at the
// box centre; each link's box is placed in its joint's frame.
std::string to_urdf(const semantic_map::SemanticMap& map, const std::string& robot_name);

// JSON: every object with its fields, the parts tree and the missing list.
std::string to_json(const semantic_map::SemanticMap& map);

// KnowRob's class of an object type (Kitchenette has none in KnowRob: semap's own class).
std::string knowrob_class(semantic_map::ObjectType type);

}  // namespace semap::map_export
