// Neighbour search: cell lists over the periodic cell (in fractional coordinates) or over the
// particles' bounding box, with a Verlet skin. Each particle searches only for partners no
// larger than itself, within 2 R_i + range + skin, so wide size spans (dmax/dmin = 19) cost
// little more than monodisperse sets: small particles scan few bins, large ones more.
#pragma once
#include <vector>

#include "cell.hpp"
#include "interactions.hpp"
#include "particles.hpp"

namespace wetdem {

struct NeighbourParams {
  double skin = 0;        // Verlet skin [m]
  double range = 0;       // interaction range beyond contact (e.g. bridge rupture) [m]
  double wall_range = 0;  // interaction range beyond contact with walls [m]
};

struct NeighbourStats {
  Index bins = 0;
  Index candidates_checked = 0;
};

// Wraps periodic positions into the cell, then fills `out`'s keys (a, b, shift) sorted by
// (a, b) and builds the CSR indices (state and outputs are left to the caller). Throws
// std::runtime_error when the cell is too small for the minimum-image convention.
NeighbourStats build_pairs(Particles& p, bool periodic, const PeriodicCell& cell,
                           const NeighbourParams& np, PairTable& out);

// Sphere-wall candidates within R + wall_range + skin of each wall plane.
void build_wall_candidates(const Particles& p, const WallBox& box, const NeighbourParams& np,
                           WallTable& out);

// Copies history (shear, flags, bridge state) from `old` to `fresh` for pairs present in both
// (by key). Returns the old pairs holding a bridge that `fresh` lacks.
std::vector<Index> carry_history(const PairTable& old, PairTable& fresh);

}  // namespace wetdem
