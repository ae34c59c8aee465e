// Flat tables of interactions. Sphere-sphere pairs are sorted by (a, b) where a is the
// particle that found the pair (the larger radius, ties broken by index). Each pair writes its
// own force slot; particles then sum their slots in a fixed order (no atomics, results
// independent of the thread count).
#pragma once
#include <cstdint>
#include <vector>

#include "vec.hpp"

namespace wetdem {

// What the interaction loop leaves for the particle pass, per pair (64 bytes, aligned).
struct alignas(64) PairOut {
  double force[3];   // total force on b exerted by a [N]
  double couple[3];  // n x shear; torque on a = -arm[0] couple, on b = -arm[1] couple
  double arm[2];     // lever arms from each centre to the contact point [m]
  Vec3 f() const { return Vec3(force[0], force[1], force[2]); }
  Vec3 c() const { return Vec3(couple[0], couple[1], couple[2]); }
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
  std::vector<double> fn;  // (P,) normal contact force on b [N], >= 0 repulsive
  // force, couple and lever arms of each pair in one cache line (PairOut): both particles of
  // the pair read them, the second one in scattered order
  std::vector<PairOut> out;  // (P,)
  // wet scenes only (empty when dry): bridge state and outputs
  std::vector<double> cap_force;  // (P,) attractive capillary force [N], >= 0
  std::vector<double> volume;     // (P,) bridge liquid [m^3] (state under volume control)
  std::vector<double> filling;    // (P,2) filling angles on a and b [rad]
  // per-particle index (CSR): pairs [a_start[i], a_start[i+1]) have a == i;
  // b_list[b_start[i] .. b_start[i+1]) are the pairs with b == i, in increasing order.
  std::vector<Index> a_start, b_start;
  std::vector<std::int32_t> b_list;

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
  void resize_outputs(Index n) { out.assign(static_cast<size_t>(n), PairOut{}); }
  // The per-step outputs are recomputed from the state after any rebuild; a rebuild drops the
  // old table's before it sizes the new one's state (peak memory).
  void release_outputs() { std::vector<PairOut>().swap(out); }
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
