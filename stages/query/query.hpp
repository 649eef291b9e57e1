#pragma once
// Class and relation queries over the semantic map with subclass reasoning (Blodow et al.
// VII-A): objects of a class or any subclass (StorageConstruct gives drawers and cupboards of
// every kind), and the paper's three: doors with two or more handles (an under-segmentation
// check), containers with both a handle and a knob, and horizontal surfaces that are counter
// tops (a storage construct below) versus tables (none below). The map frame's z is up.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "semantic_map.hpp"

namespace semap::query {

// Is `type` the class `name` or one of its subclasses (semantic_map's taxonomy)? InputError
// for an unknown class.
bool is_a(semantic_map::ObjectType type, const std::string& name);

struct SurfaceAnswer {
  int object = -1;
  bool storage_below = false;
  std::vector<int> below;  // the storage constructs under it
};

struct Answers {
  std::string asked;                      // the class asked for ("" none)
  std::vector<int> of_class;              // its objects
  std::vector<int> doors_with_several_handles;
  std::vector<int> containers_with_handle_and_knob;
  std::vector<SurfaceAnswer> surfaces;    // every CounterTop and Table of the map
};

struct Params {
  double below_reach = 1.0;  // m: a storage construct's top at most this far under a surface is below it
  double margin = 0.05;      // m: its centre within the surface's outline grown by this
};

// Has `object` a part of this type, transitively (a handle on a drawer's front is the drawer's too)?
bool has_part_of_type(const semantic_map::SemanticMap& map, int object, semantic_map::ObjectType type);

Answers answer(const semantic_map::SemanticMap& map, const std::string& asked_class, const Params& params);

nlohmann::ordered_json to_json(const semantic_map::SemanticMap& map, const Answers& answers);
std::string to_table(const semantic_map::SemanticMap& map, const Answers& answers);  // markdown

}  // namespace semap::query
