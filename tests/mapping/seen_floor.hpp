#pragma once
// A local map for the world-grid and tracker tests: the floor seen, level, from x_seen_from_m forward.
#include "stereonav/mapping/terrain_map.hpp"

namespace stereonav::mapping {

inline TerrainMap floorSeenFrom(const GridGeometry& g, double x_seen_from_m) {
  TerrainMap m;
  m.reset(g);
  for (int cell = 0; cell < g.size(); ++cell) {
    if (g.centre(cell).x() < x_seen_from_m) continue;
    m.cls[cell] = CellClass::kPassable;
    m.ground_m[cell] = 0.0f;
  }
  return m;
}

}  // namespace stereonav::mapping
