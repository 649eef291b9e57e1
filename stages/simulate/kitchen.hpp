#pragma once
// Generated kitchens: a room (walls, floor, ceiling) with a counter run of drawer stacks,
// cupboards with one or two doors, an oven with knobs, a dishwasher and a fridge, a counter top,
// a table and open shelves, each material with its own colour. Everything follows from the
// seed and a few size parameters.
#include <cstdint>
#include <string>

#include "scene.hpp"

namespace semap::simulate {

struct KitchenParams {
  double room_x = 6.0;       // m, along the counter run
  double room_y = 5.0;       // m
  double room_height = 2.7;  // m
  int base_units = 8;        // units in the counter run at most: it ends where the fridge still fits
  bool table = true;
  bool shelves = true;
  bool mesh_fixtures = false;  // handles and knobs as triangle meshes (as most labs' models give them), not boxes and cylinders
  std::uint64_t seed = 0;
};

Scene generate_kitchen(const KitchenParams& params);

}  // namespace semap::simulate
