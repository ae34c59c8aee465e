// Flat tables of interactions. Sphere-sphere pairs are sorted by (a, b) where a is the
// particle that found the pair (the larger radius, ties broken by index).
//
// Owner groups: the particles are cut into fixed groups of kGroup consecutive indices, and the
// pairs of a group are those whose a lies in it (a contiguous range, the pairs being sorted by
// a). One thread takes a whole group: it adds each pair's force and torque straight into both
// particles' sums when b lies in the same group (a local pair), and into a's sum and a cross
// record when b lies in another group (a cross pair); the particle pass then adds each
// particle's cross records. Each particle's sum so runs in one fixed order, whatever the
// number of threads: its weight; its pairs within the group, chunk by chunk of the interaction
// loop (in a chunk, the pairs apart and then the contacts, each in pair order); then its cross
// records in pair order. No atomics, and the same bits on any thread count. (Before, each pair
// wrote a 64-byte record that the particle pass read back twice, the b side scattered.)
#pragma once
#include <cstdint>
#include <vector>

#include "vec.hpp"

namespace wetdem {

// Particles per owner group. In Z-order (wetdem.packing.spatial_order) a group is a compact
// cluster: 30 % of the pairs of the dense benchmark packings (dry10k, wet10k) cross to another
// group. Fixed, not a function of the thread count: the groups set the order of every sum.
// The pair loop runs on several threads from kMinParallelBlocks groups on, 1537 spheres
// (groups of 1024 would cross 24 % of the pairs, but leave up to 3072 spheres on one thread).
constexpr Index kGroup = 512;
inline Index n_groups(Index n) {
  return (n + kGroup - 1) / kGroup;
}

// What a cross pair leaves for the particle pass of its b (48 bytes).
struct CrossOut {
  double force[3];   // force on b exerted by a [N]
  double torque[3];  // arm_b (n x shear); b's torque gets minus this [N m]
};

// kBridge: a liquid bridge joins the pair; kEvent: a bridge broke, or may form, this step
// (volume control settles these serially after the parallel loop).
enum PairFlag : std::uint8_t { kInContact = 1, kBridge = 2, kEvent = 4 };

struct PairTable {
  // key and geometry
  std::vector<std::int32_t> a, b;  // (P,)
  std::vector<std::int8_t> shift;  // (P,3) periodic image of b: x_b + h shift
  // history, carried over rebuilds by key
  std::vector<double> shear;        // (P,3) tangential contact force on b [N]
  std::vector<std::uint8_t> flags;  // (P,)
  // per-step outputs
  std::vector<double> fn;     // (P,) normal contact force on b [N], >= 0 repulsive
  std::vector<double> force;  // (P,3) total force on b exerted by a [N] (for diagnostics)
  // wet scenes only (empty when dry): bridge state and outputs
  std::vector<double> cap_force;  // (P,) attractive capillary force [N], >= 0
  std::vector<double> volume;     // (P,) bridge liquid [m^3] (state under volume control)
  std::vector<double> filling;    // (P,2) filling angles on a and b [rad]
  // per-particle index (CSR): pairs [a_start[i], a_start[i+1]) have a == i;
  // b_list[b_start[i] .. b_start[i+1]) are the pairs with b == i, in increasing order.
  std::vector<Index> a_start, b_start;
  std::vector<std::int32_t> b_list;
  // cross pairs (b in another owner group than a), derived from the keys (index_cross):
  // x_out[c] is the record of the c-th cross pair in pair order (each group writes its own
  // run of records: no cache line shared between two threads but at the runs' ends);
  // x_list[x_start[i] .. x_start[i+1]) are the records of particle i, in pair order;
  // x_group[g] counts the cross pairs of the groups before g.
  std::vector<std::int32_t> x_list;
  std::vector<Index> x_start, x_group;
  std::vector<CrossOut> x_out;
  bool cross_ready = false;  // false after any change of the keys

  Index size() const { return static_cast<Index>(a.size()); }

  bool wet = false;  // set before resize_state(): allocate the bridge arrays

  // A rebuild fills the keys (neighbour search), then the state (carried over from the old
  // table by key), drops the old table, and only then allocates the per-step outputs: the
  // two tables never hold outputs at the same time (peak memory).
  void resize_keys(Index n) {
    const size_t p = static_cast<size_t>(n);
    a.resize(p);
    b.resize(p);
    shift.assign(3 * p, 0);
  }
  void resize_state(Index n) {
    const size_t p = static_cast<size_t>(n);
    if (wet) {
      cap_force.assign(p, 0.0);
      volume.assign(p, 0.0);
      filling.assign(2 * p, 0.0);
    }
    shear.assign(3 * p, 0.0);
    flags.assign(p, 0);
    fn.assign(p, 0.0);
  }
  void resize_outputs(Index n) { force.assign(3 * static_cast<size_t>(n), 0.0); }
  // The per-step outputs are recomputed from the state after any rebuild; a rebuild drops the
  // old table's before it sizes the new one's state (peak memory).
  void release_outputs() {
    std::vector<double>().swap(force);
    std::vector<CrossOut>().swap(x_out);
  }
  // The cross pairs' index and zeroed records, from a, b and the particle count n.
  void index_cross(Index n) {
    const Index np = size();
    x_start.assign(static_cast<size_t>(n + 1), 0);
    x_group.assign(static_cast<size_t>(n_groups(n) + 1), 0);
    Index nc = 0;
    for (Index k = 0; k < np; ++k) {
      if (a[k] / kGroup != b[k] / kGroup) {
        ++x_start[b[k] + 1];
        ++x_group[a[k] / kGroup + 1];
        ++nc;
      }
    }
    for (Index i = 0; i < n; ++i) x_start[i + 1] += x_start[i];
    for (size_t g = 1; g < x_group.size(); ++g) x_group[g] += x_group[g - 1];
    x_list.resize(static_cast<size_t>(nc));
    std::vector<Index> fill(x_start.begin(), x_start.end() - 1);
    Index c = 0;
    for (Index k = 0; k < np; ++k)
      if (a[k] / kGroup != b[k] / kGroup) x_list[fill[b[k]]++] = static_cast<std::int32_t>(c++);
    x_out.assign(static_cast<size_t>(nc), CrossOut{});
    cross_ready = true;
  }
  void resize(Index n) {
    resize_keys(n);
    resize_state(n);
    resize_outputs(n);
  }
};

// Sphere-wall candidates, sorted by particle; walls are frictionless (normal force only).
struct WallTable {
  std::vector<std::int32_t> particle;  // (W,)
  std::vector<std::int8_t> wall;       // (W,) 0..5: 2k lower / 2k+1 upper wall of axis k
  std::vector<double> fn;              // (W,) normal force pushing the sphere away [N]
  std::vector<Index> start;            // (N+1,) CSR by particle

  Index size() const { return static_cast<Index>(particle.size()); }
};

}  // namespace wetdem
