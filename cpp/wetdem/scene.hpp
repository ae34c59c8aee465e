// The scene owns particles, domain, interactions and laws, and advances them with velocity
// Verlet. Inputs are validated in Python; the core trusts them but still stops cleanly when a
// run becomes unstable (non-finite state, runaway displacements).
#pragma once
#include <array>
#include <cstddef>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "cell.hpp"
#include "contact/hertz_mindlin.hpp"
#include "contact/linear.hpp"
#include "interactions.hpp"
#include "neighbours.hpp"
#include "particles.hpp"
#include "servo.hpp"
#include "wet.hpp"

namespace wetdem {

enum class ContactModel { kLinear = 0, kHertzMindlin = 1 };

struct Energy {
  double kinetic_translational = 0, kinetic_rotational = 0;
  double elastic_normal = 0, elastic_tangential = 0;
  double friction = 0, viscous = 0, local_damping = 0;  // cumulated dissipation [J]
  double boundary_work = 0;                             // cumulated work done on the sample [J]
};

struct StepTimers {
  double neighbours = 0, forces = 0, integration = 0;  // seconds, cumulated
};

struct SceneCheckpoint;

class Scene {
 public:
  Particles p;
  bool periodic = true;
  PeriodicCell cell;
  WallBox walls;
  BoundaryControl control;

  ContactModel model = ContactModel::kLinear;
  contact::Linear linear;
  contact::HertzMindlin hertz;
  Wet wet;  // capillary law and liquid (inactive: a dry scene pays nothing for it)

  double dt = 0;
  double local_damping = 0;  // Cundall coefficient alpha in [0, 1)
  Vec3 gravity = Vec3::Zero();
  bool rotations = true;
  bool track_energy = false;
  bool check_stability = true;
  NeighbourParams nparams;
  double user_range = 0;  // range asked for by the user; bridges may widen nparams.range

  PairTable pairs;
  WallTable wall_contacts;

  Index step_count = 0;
  double time = 0;
  Index rebuilds = 0;
  // Servo: cap each stress-controlled axis's gain at the stability limit of the dashpots'
  // instantaneous response (apply_control); steps in which the cap bound
  bool servo_viscous_cap = true;
  Index servo_capped_steps = 0;
  NeighbourStats last_stats;  // of the last neighbour build
  Energy energy;  // dissipation and boundary-work accumulators (stored parts computed on demand)
  StepTimers timers;
  bool timing = false;
  // The particle pass's block path (pair sums three lanes at a time, damping and both half
  // kicks lane by lane: pair_sums.hpp, kick.hpp) in the middle of a run. Off, every step takes
  // the per-particle path, the slower reference it gives the bits of (tests, bench_ab.py).
  bool lane_kicks = true;
  Index lane_steps = 0;  // particle passes that took it (diagnostics)

  // Failure report of the last run(): empty when fine.
  std::string error;
  Index error_step = -1;

  // Largest boundary strain per step (|rate| dt, any axis or shear entry of the velocity
  // gradient) accepted for an imposed rate (the Python edge refuses more). Above it the affine
  // motion between touching neighbours (2 eps R per step) outruns the contacts: overlaps of
  // 0.1-1 % of R, typical of quasi-static packings, would build up in a step or two, the
  // Verlet skin (0.25 R) would last a few dozen steps and a box or cell would halve in under
  // 700 steps. The packings' servos stay at 5e-4.
  static constexpr double kMaxStepStrain = 1e-3;
  // The run stops (error) when the boundary's strain per step passes this: a servo running
  // away (gain or max_rate far too large), a cell or box that would halve within 7 steps. Not
  // kMaxStepStrain: a servo past its stability limit oscillates around its target at up to
  // 0.017 per step (measured, tests/test_dashpot_stability.py: a failure to settle, not a
  // blow-up); a collapsing box or cell is caught by its size (domain_error, cell_size_error).
  double max_step_strain = 100.0 * kMaxStepStrain;

  // d(measured stress_k)/d(strain rate_j) [Pa s] of the dashpots at the last force evaluation
  // (zero without a dashpot or stress control), compression positive; walls: diagonal
  Mat3 viscous_modulus() const { return viscous_modulus_; }

  // Advance n steps; returns the number of steps done (fewer when an error stopped the run).
  Index run(Index n);

  // Diagnostics (compression positive stresses, (3,3) row-major).
  Mat3 love_stress(int part) const;  // part: 0 all, 1 contact, 2 capillary
  Mat3 boundary_stress() const;      // walls: mean-stress theorem; periodic: face tractions
  Vec3 wall_stress() const;          // mean normal wall force / face area per axis
  double volume() const { return periodic ? cell.volume() : walls.volume(); }
  Energy energies() const;
  // Branch vector of pair k: centre of a to centre of b's periodic image [m].
  Vec3 branch(Index k) const {
    Vec3 d = load3(p.pos.data(), pairs.b[k]) - load3(p.pos.data(), pairs.a[k]);
    if (periodic)
      d += cell.h * Vec3(pairs.shift[3 * k], pairs.shift[3 * k + 1], pairs.shift[3 * k + 2]);
    return d;
  }  // kinetic and elastic parts filled in from the state
  double critical_timestep() const;  // Gershgorin bound from the current contacts (inf if none)
  // The linearised contact springs of the current state, for an exact (spectral) stability
  // limit assembled outside the kernel: per pair slot (P,) the normal and tangential
  // stiffness at its overlap and the two arms to the contact point (all 0 where apart); per
  // sphere-wall contact its particle, wall and normal stiffness (0 where apart); and the
  // Gershgorin limit of the dashpot-damped rows (inf without a dashpot).
  struct Springs {
    std::vector<double> kn, kt, arm_a, arm_b;
    std::vector<Index> wall_particle;
    std::vector<int> wall;
    std::vector<double> wall_kn;
    double dt_damped = std::numeric_limits<double>::infinity();
  };
  Springs contact_springs() const;
  std::vector<double> resultant_forces() const;  // (N,3) undamped resultant on each particle
  double unbalanced_force_ratio() const;
  void rebuild();  // force a neighbour rebuild (after editing the state)
  // Coincident centres (closer than `fraction` x the smaller radius) among the pairs of the last
  // build, which hold every such pair (each is within contact): the one first in (smaller
  // index, larger index) order, as (i, j, distance); i = -1 when there is none.
  std::tuple<Index, Index, double> first_coincident(double fraction) const;
  void invalidate() { forces_valid_ = false; }
  // Widen the neighbour range to the widest possible bridge (after a suction or liquid change);
  // a wider range forces a rebuild at the next step.
  void update_range();
  double bridge_reach() const;
  // A bridge's filling angles are outputs, not state, and so is its volume under suction
  // control: the step computes forces (and which pairs hold a bridge) only, and these are
  // evaluated here, at the current positions and the suction of the last force evaluation (or
  // the bridge's volume, under volume control), for every pair that holds a bridge (0 for the
  // others). Every reader of pairs.volume / pairs.filling calls it first (the bindings'
  // interactions and checkpoints); it costs nothing when nothing ran since the last call.
  void settle_bridge_shapes();
  // Bytes of the arrays a step reads or writes: the particles', the pair table's (not the
  // filling angles, read-time outputs) and the bridge laws' per-pair memos. Above
  // stream_threshold_bytes() (cache.hpp) the interaction loop streams its pair records.
  std::size_t step_bytes() const;
  // Whether the last force evaluation streamed its pair records (a diagnostic for benchmarks)
  bool streamed_records() const { return streamed_; }

 private:
  friend struct SceneCheckpoint;  // the bindings' exact save/load of every field
  bool forces_valid_ = false;
  bool streamed_ = false;  // the last force evaluation streamed its pair records
  // pairs.filling (and, under suction control, pairs.volume) await settle_bridge_shapes, for
  // the flags that the last force evaluation set (at this suction)
  bool shapes_stale_ = false;
  double shapes_suction_ = 0.0;
  double eval_dt_ = 0;  // time step of the force evaluation: dt in steps, 0 on re-evaluation
  bool force_rebuild_ = false;
  std::vector<double> pos_at_build_;
  Mat3 h_at_build_ = Mat3::Identity();
  Vec3 lo_at_build_ = Vec3::Zero(), hi_at_build_ = Vec3::Zero();
  double max_cut_ = 0;
  std::vector<double> damp_force_, damp_torque_;  // (N,3), kept only when tracking energy
  std::vector<double> damp_work_, kick_work_;     // per-particle damping work terms (idem)
  double max_disp2_ = 0;  // largest squared displacement since the last build (last drift)
  // drying path: per pair slot (r_a, r_b, rupture distance), and the law + suction it is for
  std::vector<double> rupture_;
  std::vector<unsigned char> rupture_key_;
  // table law under suction control: per pair slot, what depends on the two radii alone
  // (rupture gap, interpolation column; see capillary::TableSlot), reset with the same key
  std::vector<capillary::TableSlot> table_slots_;
  // every other suction law: per pair slot, the last bridge (capillary::BridgeMemo), same key
  std::vector<capillary::BridgeMemo> memos_;
  // volume control: per pair slot, the rupture distance and last force (capillary::VolumeMemo)
  std::vector<capillary::VolumeMemo> volume_memos_;
  Mat3 stress_now_ = Mat3::Zero();  // Love stress of the last force evaluation (when needed)
  // d(measured stress_k)/d(strain rate_j) of the dashpots at the last force evaluation [Pa s]
  // (stress control with a dashpot only; else zero): the servo's viscous response
  Mat3 viscous_modulus_ = Mat3::Zero();

  // Overlap [m] of sphere-wall contact k with its wall (> 0: touching).
  double wall_overlap(Index k) const {
    const Index i = wall_contacts.particle[k];
    const int wall = wall_contacts.wall[k], ax = wall / 2;
    const double xi = p.pos[3 * i + ax];
    const double dist = (wall % 2 == 0) ? xi - walls.lo[ax] : walls.hi[ax] - xi;
    return p.radius[i] - dist;
  }
  bool needs_rebuild() const;
  void compute_forces();
  template <class Law, class Cap>
  void pair_forces(const Law& law, const Cap& cap, double& friction, double& viscous);
  void settle_bridge_events();
  template <class Law>
  void wall_forces(const Law& law, double& dissipation);
  struct Gershgorin {
    double w2 = 0;  // bound of the highest angular frequency squared [1/s^2]
    // smallest leapfrog limit of the dashpot-damped rows [s] (inf without a dashpot)
    double dt_damped = std::numeric_limits<double>::infinity();
  };
  template <class Law>
  Gershgorin gershgorin(const Law& law) const;
  template <class Law>
  Springs springs(const Law& law) const;
  // finish: sum pair slots, damp, second half kick (kick: fraction of dt); start: first half
  // kick and drift of the next step (updates max_disp2_, the cell or walls, error)
  void particle_pass(bool finish, double kick, bool start);
  void apply_control();
  // O(1) checks of the boundary in run(): empty when fine, else what went wrong.
  // The strain per step of the rates the next drift will use (above kMaxStepStrain).
  std::string step_strain_error() const;
  // Walls passed through each other or closer than the largest sphere diameter; cell vectors
  // non-finite or inverted (det <= 0).
  std::string domain_error(double rmax) const;
  // Periodic cell narrower than twice the largest interaction distance (before a rebuild).
  std::string cell_size_error(double rmax) const;
};

}  // namespace wetdem
