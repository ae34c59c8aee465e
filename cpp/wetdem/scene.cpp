#include "scene.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <type_traits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "cache.hpp"
#include "contact/batch.hpp"
#include "kick.hpp"
#include "pair_sums.hpp"
#include "reduce.hpp"

namespace wetdem {
namespace {

constexpr double kWallRadius = 1e100;  // a wall is a sphere of (practically) infinite radius
// |d|^2 > kApart (ra + rb)^2 guarantees gap = |d| - ra - rb > 0 after rounding
constexpr double kApart = 1.0 + 1e-10;

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Cundall's damping term of one component: copysign(mag, -v) where v != 0, +0 where v = +-0
// (mag = alpha |f| >= 0). The same bits as std::copysign and the select, in integer operations:
// GCC compiled the select as a branch on the sign of a velocity (unpredictable) and the
// copysign through an 8-byte store reloaded 16 bytes wide, which the core cannot forward (13 %
// of the particle pass's samples at one instruction).
WETDEM_INLINE inline double damping_term(double mag, double v) {
  constexpr std::uint64_t kSign = std::uint64_t{1} << 63;
  std::uint64_t mb, vb;
  std::memcpy(&mb, &mag, sizeof mag);
  std::memcpy(&vb, &v, sizeof v);
  const std::uint64_t keep = -static_cast<std::uint64_t>((vb << 1) != 0);  // v != +-0 (NaN too)
  const std::uint64_t r = ((mb & ~kSign) | (~vb & kSign)) & keep;
  double out;
  std::memcpy(&out, &r, sizeof r);
  return out;
}

// When the arrays of a step outgrow the last-level cache (Scene::step_bytes above
// stream_threshold_bytes, cache.hpp), the pair records (64 B a pair) do not stay cached until
// the particle pass reads them, and a plain store first reads the line it overwrites; a
// streaming store skips that read: the record is written whole, 16 bytes at a time into one
// write-combining buffer. The same bits. Measured (interleaved A/Bs, benchmarks/RESULTS.md):
// dry100k x1.22 on a 32 MiB L3 (stop 19); wet10k, 10.7 MB of arrays, on an 8 MiB L3 x1.07 /
// x1.09 on one thread and x1.13 / x1.23 on two (minima / medians, stop 28). On the 32 MiB
// L3, tiled scenes from 0.8 of the cache x1.06-1.16 on one thread (stop 28). Where the arrays
// fit, the records stay in the cache for the particle pass, which streaming would send to
// memory: below 0.4 of that cache x0.80-0.94.
WETDEM_INLINE inline void stream_record(PairOut& o, const double f[3], const double c[3],
                                        double arm0, double arm1) {
#if defined(__SSE2__)
  double* d = o.force;  // force[3], couple[3], arm[2]: 8 consecutive doubles, one line
  _mm_stream_pd(d, _mm_set_pd(f[1], f[0]));
  _mm_stream_pd(d + 2, _mm_set_pd(c[0], f[2]));
  _mm_stream_pd(d + 4, _mm_set_pd(c[2], c[1]));
  _mm_stream_pd(d + 6, _mm_set_pd(arm1, arm0));
#else
  for (int q = 0; q < 3; ++q) {
    o.force[q] = f[q];
    o.couple[q] = c[q];
  }
  o.arm[0] = arm0;
  o.arm[1] = arm1;
#endif
}

inline Vec3 wall_normal(int wall) {  // unit normal pointing from the wall into the box
  Vec3 n = Vec3::Zero();
  n[wall / 2] = (wall % 2 == 0) ? 1.0 : -1.0;
  return n;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Forces

template <class Law, class Cap>
void Scene::pair_forces(const Law& law, const Cap& cap, double& friction, double& viscous) {
  constexpr bool kWet = !std::is_same_v<Cap, NoCapillary>;
  const bool by_suction = wet.by_suction(), drying = wet.drying;
  const double suction = wet.suction;
  const bool need_stress = control.any_stress() && periodic;
  const bool need_power = track_energy && periodic;
  // the dashpots' answer to the cell's strain rate, for the servo (apply_control)
  const bool need_eta = need_stress && law.beta > 0;
  const Index np = pairs.size();
  const Mat3 L = cell.L;
  const double step = eval_dt_;  // 0 when re-evaluating a state: springs do not advance
  Mat3 sigma = Mat3::Zero();
  // Drying path: a pair apart and without a bridge needs the law only within its rupture
  // distance, a function of the two radii alone at this law and suction. It is memoised per
  // pair slot, keyed by the two radii (a rebuild reorders the slots; a stale entry is simply
  // recomputed), and the whole memo by the law's parameters and the suction.
  // The table law keeps more per slot (capillary::TableSlot, the same key): its rupture gap
  // and the interpolation column of the pair's current eta cell, so that a bridge costs a
  // contraction, not a tricubic blend, in steps where it stays in its cell.
  constexpr bool kTable = std::is_same_v<Cap, capillary::YoungLaplaceTable>;
  // volume control: exactly the laws with a force formula of their own (closed_form.hpp)
  constexpr bool kVolume = capillary::has_volume_force<Cap>::value;
  if (kWet && by_suction == kVolume)
    throw std::logic_error("pair_forces: the law's control is not the scene's");
  const bool memo = kWet && by_suction && drying;
  const bool slots = kTable && by_suction;  // (always, for the table law: a suction law)
  if (kTable && !slots) throw std::logic_error("pair_forces: the table law without suction");
  // Every other suction law keeps the pair's last bridge (capillary::BridgeMemo): a contact
  // costs a comparison, not a law. A volume-controlled bridge keeps its rupture distance and
  // its last force (capillary::VolumeMemo): a contact, or a bridge whose gap does not change,
  // costs a comparison. All are keyed per slot by the radii (and the memos by control and
  // gap), and reset together when the law, its parameters or the suction change.
  if constexpr (kWet) {
    // (compared in place: no allocation in the step)
    const size_t nk = sizeof(Cap) + sizeof(double) + 1;
    const auto model_byte = static_cast<unsigned char>(wet.model);
    const bool same =
        rupture_key_.size() == nk && std::memcmp(rupture_key_.data(), &cap, sizeof(Cap)) == 0 &&
        std::memcmp(rupture_key_.data() + sizeof(Cap), &suction, sizeof(double)) == 0 &&
        rupture_key_.back() == model_byte;
    if (!same) {
      rupture_key_.resize(nk);
      std::memcpy(rupture_key_.data(), &cap, sizeof(Cap));
      std::memcpy(rupture_key_.data() + sizeof(Cap), &suction, sizeof(double));
      rupture_key_.back() = model_byte;
      rupture_.clear();
      table_slots_.clear();
      memos_.clear();
      volume_memos_.clear();
    }
    // (a resize keeps the entries, valid by their keys, and adds empty ones)
    const size_t n1 = static_cast<size_t>(np);
    if (memo && !kTable) rupture_.resize(3 * n1, std::numeric_limits<double>::quiet_NaN());
    if (slots) table_slots_.resize(n1);
    if (!kTable && !kVolume) memos_.resize(n1);
    if (kVolume) volume_memos_.resize(n1);
    // the step sets the bridges' forces and flags only (and, under volume control, the events
    // that move liquid); their volumes under suction, and filling angles, await a reader
    shapes_stale_ = true;
    shapes_suction_ = suction;
  }

  // The pairs go through in chunks of kChunk consecutive pairs, stage by stage: geometry and
  // the cheap reject for the whole chunk, then the normals (a square root and a division per
  // pair), the bridges, the contacts as one batch (contact::evaluate), and last the stress
  // sums. The stages need no branch that depends on the pair (a reject or a contact is an
  // index that advances, not a jump the core must guess: that is where the time went), and
  // the batch vectorises. Each pair goes through the same operations in the same order as a
  // pair at a time, and every sum is taken in pair order within the fixed blocks of
  // block_sum: the bits do not change, whatever the thread count.
  // stress (9), slip and viscous work, bridge events; viscous modulus (xx yy zz xy xz yz)
  using Acc = std::array<double, 18>;
  // (a chunk's contacts fit one batch; wet chunks are shorter: the bridges' slots and the
  // law's tables crowd the L1 cache, and at 100 000 spheres 8 pairs ran 10-20 % faster than 32,
  // at 10 000 the same within the noise; dry, 32 is 8 % faster than 8 at 10 000. The table
  // law's bridges are evaluated a chunk at a time (table_bridges), which longer chunks favour:
  // at 10 000, 16 and 32 pairs ran 5-10 % faster than 8; at 100 000, 16 the same as 8, 32 7 %
  // slower.)
  constexpr int kChunk = kTable ? 16 : kWet ? 8 : contact::kBatch;
  static_assert(kChunk <= capillary::TableBatch::kMax, "a chunk's bridges fit one batch");
  struct Chunk {
    Index k[kChunk];                     // surviving pairs of the chunk, in pair order
    double d[kChunk][3], dist2[kChunk];  // branch a -> b, its squared length
    double ra[kChunk], rb[kChunk];       // radii
    double n[kChunk][3], gap[kChunk];    // unit normal, surface gap
    double fcap[kChunk];                 // capillary force (attraction) [N]
    double f[kChunk][3];                 // total force on b, for the stress sums
    int contact[kChunk], apart[kChunk];  // survivors in contact (gap < 0), and apart
  };

  const bool sums = need_stress || need_power;
  // The 27 periodic images h s, s in {-1, 0, 1}^3 (the only shifts a pair holds), each the
  // same expression as h * Vec3(s) in the loop, so the same bits: a pair adds its entry, at
  // index 9 (s0 + 1) + 3 (s1 + 1) + (s2 + 1), instead of converting its shift and
  // multiplying (a 3 x 3 product per pair: about 20 instructions of the reject stage's 50).
  alignas(16) double image[27][3];
  if (periodic) {
    for (int i = 0; i < 27; ++i) {
      const Vec3 hs = cell.h * Vec3(double(i / 9 - 1), double((i / 3) % 3 - 1), double(i % 3 - 1));
      for (int q = 0; q < 3; ++q) image[i][q] = hs[q];
    }
  }
  // Above this many spheres, positions, velocities and spins (72 B per sphere) are far larger
  // than L2 and their b sides are fetched a chunk ahead (below).
  constexpr Index kFarParticles = 32768;
  // The records go straight to memory when the step's arrays outgrow the last-level cache
  // (stream_record; the same bits either way)
  streamed_ = step_bytes() > stream_threshold_bytes();
  const bool streamed = streamed_;
  const Acc tot = block_sum_ranges<18>(np, [&](Index b0, Index b1, Acc& block_acc) {
    Chunk c;
    contact::Batch B;
    Acc acc = block_acc;  // (a local, for the same reason as the pointers below)
    // The arrays through raw pointers held in this function's locals: the flag bytes stored
    // here may alias any memory (a char type), so pointers read through the scene or the
    // lambdas' captures were read again after every such store (two loads per array in the
    // scatter); locals whose address does not escape need no reload.
    const std::int32_t* const pa = pairs.a.data();
    const std::int32_t* const pb = pairs.b.data();
    const std::int8_t* const shift = pairs.shift.data();
    std::uint8_t* const flags = pairs.flags.data();
    double* const shear = pairs.shear.data();
    double* const fn = pairs.fn.data();
    PairOut* const out = pairs.out.data();
    double* const cap_force = pairs.cap_force.data();
    const double* const volume = pairs.volume.data();
    const double* const radius = p.radius.data();
    const double* const mass = p.mass.data();
    const double* const x = p.pos.data();
    const double* const v = p.vel.data();
    const double* const w = p.omega.data();
    capillary::TableSlot* const slot_p = table_slots_.data();
    double* const rupture_p = rupture_.data();
    capillary::BridgeMemo* const memo_p = memos_.data();
    capillary::VolumeMemo* const vmemo_p = volume_memos_.data();
    const Mat3 Lc = cell.L;
    const double* const img = &image[0][0];
    const bool per = periodic, rot = rotations, dashpot = law.beta > 0;
    const bool far = p.n > kFarParticles;
    // (a local copy: the loop's byte stores to flags could alias a captured reference)
    const bool stream = streamed;

    // Stage 1: geometry and the cheap reject. Returns whether pair k goes on to the normals.
    auto survive = [&](Index k, Chunk& c, int s) WETDEM_INLINE {
      const Index a = pa[k], b = pb[k];
      Vec3 d = load3(x, b) - load3(x, a);
      if (per) {
        const int im = 9 * shift[3 * k] + 3 * shift[3 * k + 1] + shift[3 * k + 2] + 13;
        d += load3(img, im);
      }
      const double ra = radius[a], rb = radius[b];
      const double dist2 = d.squaredNorm(), rsum = ra + rb;
      // (written whether or not the pair survives: slot s is free until it does)
      c.k[s] = k;
      for (int q = 0; q < 3; ++q) c.d[s][q] = d[q];
      c.dist2[s] = dist2;
      c.ra[s] = ra;
      c.rb[s] = rb;
      // Cheap reject before the square root and the history: a pair neither touching nor
      // bridged that stays apart has all its outputs at zero already (zeroed when it left
      // contact or lost its bridge, or never set), and nothing in it changes this step. The
      // margins keep the test conservative against the rounding of gap = |d| - ra - rb.
      // (bitwise, not short-circuit: no branch to mispredict on a dry scene)
      const bool held = (flags[k] & (kInContact | kBridge)) != 0;
      const bool near = !(dist2 > kApart * rsum * rsum);
      if constexpr (!kWet) {
        return held | near;
      } else {
        if (held | near) return true;
        if (!memo) return false;  // wetting path or volume control: bridges form only at contact
        double rup;
        if constexpr (kTable) {
          capillary::TableSlot& sl = slot_p[k];
          rup =
              (sl.r1 == ra && sl.r2 == rb) ? sl.rupture(ra, rb) : cap.prepare(ra, rb, suction, sl);
        } else {
          double* rc = &rupture_p[3 * k];
          if (rc[0] != ra || rc[1] != rb) {
            rc[0] = ra;
            rc[1] = rb;
            rc[2] = cap.rupture_distance(ra, rb, suction);
          }
          rup = rc[2];
        }
        const double reach = rsum + (1.0 + 1e-6) * rup;
        return !(dist2 > kApart * reach * reach);  // NaN or inf reach: evaluate
      }
    };

    // A suction-controlled bridge's flag (or its absence); returns its force. Its volume and
    // filling angles are outputs, evaluated when read (settle_bridge_shapes).
    auto suction_bridge = [&](Index k, const capillary::Bridge& br) WETDEM_INLINE {
      if (br.exists) {
        flags[k] |= kBridge;
        return br.force;
      }
      flags[k] &= static_cast<std::uint8_t>(~kBridge);
      return 0.0;
    };
    // Stage 3: the bridge of survivor s (wet scenes).
    auto bridge = [&](Chunk& c, int s, Acc& acc) WETDEM_INLINE {
      const Index k = c.k[s];
      const double ra = c.ra[s], rb = c.rb[s], gap = c.gap[s];
      const Vec3 n(c.n[s][0], c.n[s][1], c.n[s][2]);
      // Capillary part: the bridge force along -n (attraction), evaluated for pairs that hold a
      // bridge or may get one; a broken bridge or a contact waiting for liquid is an event.
      double fcap = 0.0;
      if constexpr (kWet) {
        const bool had = flags[k] & kBridge;
        if constexpr (!kVolume) {
          if (had || drying || gap < 0.0) {
            const capillary::Bridge br = capillary::eval_memo(cap, ra, rb, gap, suction, memo_p[k]);
            fcap = suction_bridge(k, br);
          }
        } else if (had) {
          // (the filling angles are outputs, evaluated when read: settle_bridge_shapes)
          if (!capillary::eval_volume_memo(cap, ra, rb, gap, volume[k], vmemo_p[k], fcap)) {
            // rupture: the serial pass returns the liquid to the particles
            flags[k] = static_cast<std::uint8_t>((flags[k] & ~kBridge) | kEvent);
            acc[11] += 1;
          }
        } else if (gap < 0.0 && !(flags[k] & kInContact)) {
          flags[k] |= kEvent;  // new contact: a bridge may form from free liquid
          acc[11] += 1;
        }
        cap_force[k] = fcap;
      }
      c.fcap[s] = fcap;
    };
    // Stage 3 of the table law under suction, for the whole chunk: the bridges that need the
    // table are queued and evaluated together (capillary::TableBatch), each through the
    // operations of cap.eval_dem(), so the same bits (tests/test_bridge_memos.py).
    auto table_bridges = [&](Chunk& c, int ns) WETDEM_INLINE {
      if constexpr (kTable) {
        capillary::TableBatch tb;
        int queued[kChunk];
        int nq = 0;
        for (int s = 0; s < ns; ++s) {
          const Index k = c.k[s];
          const double gap = c.gap[s];
          double fcap = 0.0;
          if ((flags[k] & kBridge) || drying || gap < 0.0) {
            capillary::Bridge br;
            if (cap.eval_dem_begin(c.ra[s], c.rb[s], gap, suction, slot_p[k], br, tb)) {
              queued[nq++] = s;
              continue;
            }
            fcap = suction_bridge(k, br);
          }
          cap_force[k] = fcap;
          c.fcap[s] = fcap;
        }
        if (nq == 0) return;
        cap.eval_dem_finish(tb, suction);
        for (int j = 0; j < nq; ++j) {
          const int s = queued[j];
          const Index k = c.k[s];
          capillary::Bridge br;
          cap.slot_bridge(c.ra[s], c.rb[s], slot_p[k], br);
          const double fcap = suction_bridge(k, br);
          cap_force[k] = fcap;
          c.fcap[s] = fcap;
        }
      }
    };
    // Outputs of survivor s, apart (gap >= 0): no contact force, the bridge's if any.
    auto apart = [&](Chunk& c, int s) WETDEM_INLINE {
      const Index k = c.k[s];
      const double fcap = c.fcap[s];
      const Vec3 n(c.n[s][0], c.n[s][1], c.n[s][2]);
      flags[k] &= static_cast<std::uint8_t>(~kInContact);
      fn[k] = 0.0;
      const Vec3 f = -fcap * n;
      PairOut& o = out[k];
      if (stream) {  // (streamed whole: the arms as 0, which multiply a zero couple)
        constexpr double zero[3] = {0.0, 0.0, 0.0};
        for (int q = 0; q < 3; ++q) {
          shear[3 * k + q] = 0.0;
          c.f[s][q] = f[q];
        }
        stream_record(o, c.f[s], zero, 0.0, 0.0);
      } else {
        for (int q = 0; q < 3; ++q) {
          shear[3 * k + q] = 0.0;
          o.force[q] = f[q];
          o.couple[q] = 0.0;
          c.f[s][q] = f[q];
        }
      }
    };

    // Stage 4: the contacts of the chunk, as one batch (contact::evaluate): gather, evaluate
    // (vectorised across contacts), scatter in pair order.
    auto gather = [&](const Chunk& c, int s, contact::Batch& B, int j) WETDEM_INLINE {
      const Index k = c.k[s];
      const Index a = pa[k], b = pb[k];
      for (int q = 0; q < 3; ++q) B.n[q][j] = c.n[s][q];
      B.overlap[j] = -c.gap[s];
      B.ra[j] = c.ra[s];
      B.rb[j] = c.rb[s];
      // (the reduced mass serves only the dashpot: no division without one)
      if (dashpot) {
        const double ma = mass[a], mb = mass[b];
        B.meff[j] = ma * mb / (ma + mb);
      } else {
        B.meff[j] = 0.0;
      }
      B.fcap[j] = c.fcap[s];
      const Vec3 dv = load3(v, b) - load3(v, a);
      const bool had = flags[k] & kInContact;
      Vec3 ld = Vec3::Zero();
      if (per) ld = Lc * Vec3(c.d[s][0], c.d[s][1], c.d[s][2]);
      for (int q = 0; q < 3; ++q) {
        B.dv[q][j] = dv[q];
        B.wa[q][j] = w[3 * a + q];
        B.wb[q][j] = w[3 * b + q];
        B.ld[q][j] = ld[q];
        B.fs[q][j] = had ? shear[3 * k + q] : 0.0;
      }
    };
    auto scatter = [&](Chunk& c, int s, const contact::Batch& B, int j, Acc& acc) WETDEM_INLINE {
      const Index k = c.k[s];
      acc[10] += B.viscous[j];  // work of the viscous normal part
      acc[9] += B.slip[j];      // work of sliding (+0 without slip: the same sum)
      flags[k] |= kInContact;
      fn[k] = B.fn[j];
      if (stream) {
        double cp[3];
        for (int q = 0; q < 3; ++q) {
          shear[3 * k + q] = B.fs[q][j];
          c.f[s][q] = B.f[q][j];
          cp[q] = B.cp[q][j];
        }
        stream_record(out[k], c.f[s], cp, B.arm_a[j], B.arm_b[j]);
      } else {
        PairOut& o = out[k];
        for (int q = 0; q < 3; ++q) {
          shear[3 * k + q] = B.fs[q][j];
          o.force[q] = B.f[q][j];
          o.couple[q] = B.cp[q][j];
          c.f[s][q] = B.f[q][j];
        }
        o.arm[0] = B.arm_a[j];
        o.arm[1] = B.arm_b[j];
      }
    };

    for (Index k0 = b0; k0 < b1; k0 += kChunk) {
      const Index k1 = std::min(b1, k0 + kChunk);
      int ns = 0, nc = 0;
      if constexpr (kTable) {
        // (a slot is 2 cache lines that a large scene holds in memory, read by the reject and
        // the bridge stages: fetch the next chunk's while this one is evaluated; 100k wet
        // forces 41.5 -> 37 ms per step at chunks of 32, when a slot spanned 3 lines)
        if (slots) {
          static_assert(alignof(capillary::TableSlot) == 64, "slots start on a cache line");
          for (Index k = k0 + kChunk; k < std::min(np, k1 + kChunk); ++k) {
            const char* sl = reinterpret_cast<const char*>(&slot_p[k]);
            for (size_t off = 0; off < sizeof(capillary::TableSlot); off += 64)
              __builtin_prefetch(sl + off);
          }
        }
      }
      // (the next chunk's b sides, in a large scene. In four interleaved A/Bs of dry100k the
      // median step was 3-8 % faster, the fastest -2 to +7 %: it hides a latency that grows
      // when the VM's memory is contended; wet100k x1.02-1.04 median. At 10 000 spheres,
      // whose arrays the L2 nearly holds, it cost 1 %: hence only above kFarParticles)
      if (far) {
        for (Index k = k0 + kChunk; k < std::min(np, k1 + kChunk); ++k) {
          const Index bn = pb[k];
          __builtin_prefetch(&x[3 * bn]);
          __builtin_prefetch(&v[3 * bn]);
          __builtin_prefetch(&w[3 * bn]);
        }
      }
      for (Index k = k0; k < k1; ++k) ns += static_cast<int>(survive(k, c, ns));
      // Stage 2: normals and gaps, as dist = |d|, n = d (1 / dist). One division for the
      // three components: each is within an ulp of d / dist, and the dry step 3-5 % faster
      // than with three (dry10k forces 1021 -> 951 us per step, minima of an interleaved A/B).
      for (int s = 0; s < ns; ++s) {
        const double dist = std::sqrt(c.dist2[s]);
        c.gap[s] = dist - c.ra[s] - c.rb[s];
        const double inv = 1.0 / dist;
        for (int q = 0; q < 3; ++q) c.n[s][q] = c.d[s][q] * inv;
      }
      if constexpr (kTable) table_bridges(c, ns);
      int na = 0;
      for (int s = 0; s < ns; ++s) {
        if constexpr (!kWet)
          c.fcap[s] = 0.0;
        else if constexpr (!kTable)  // (the table law's bridges: table_bridges, above)
          bridge(c, s, acc);
        // (sorted into contacts and pairs apart without a branch)
        const bool touch = c.gap[s] < 0.0;
        c.contact[nc] = s;
        c.apart[na] = s;
        nc += static_cast<int>(touch);
        na += static_cast<int>(!touch);
      }
      for (int j = 0; j < na; ++j) apart(c, c.apart[j]);
      for (int j = 0; j < nc; ++j) gather(c, c.contact[j], B, j);
      B.m = nc;
      if (per)
        rot ? contact::evaluate_batch<true, true>(law, B, step)
            : contact::evaluate_batch<true, false>(law, B, step);
      else
        rot ? contact::evaluate_batch<false, true>(law, B, step)
            : contact::evaluate_batch<false, false>(law, B, step);
      for (int j = 0; j < nc; ++j) scatter(c, c.contact[j], B, j, acc);
      if (sums) {
        // sum f_r d_q into acc[3 r + q] in pair order, two sums to a vector register:
        // (0 1) (3 4) (6 7) take f_r (d_0, d_1), (2 5) (f_0, f_1) d_2, 8 alone. Every
        // survivor, without a branch: a pair apart without a bridge has f = +-0, and a term
        // +-0 leaves every sum's bits as they are (each starts at +0, so none is ever -0)
        using V2 = double __attribute__((vector_size(16)));
        V2 s01 = {acc[0], acc[1]}, s34 = {acc[3], acc[4]}, s67 = {acc[6], acc[7]};
        V2 s25 = {acc[2], acc[5]};
        double s8 = acc[8];
        for (int s = 0; s < ns; ++s) {
          const double f0 = c.f[s][0], f1 = c.f[s][1], f2 = c.f[s][2], d2 = c.d[s][2];
          const V2 dxy = {c.d[s][0], c.d[s][1]}, f01 = {f0, f1};
          s01 += f0 * dxy;
          s34 += f1 * dxy;
          s67 += f2 * dxy;
          s25 += f01 * d2;
          s8 += f2 * d2;
        }
        acc[0] = s01[0];
        acc[1] = s01[1];
        acc[2] = s25[0];
        acc[3] = s34[0];
        acc[4] = s34[1];
        acc[5] = s25[1];
        acc[6] = s67[0];
        acc[7] = s67[1];
        acc[8] = s8;
      }
      if (need_eta) {
        // H_kj = (1/V) sum c (d_k n_k)(d_j n_j) over the contacts: an affine strain rate
        // r_j (compression positive) closes each contact at r_j d_j n_j, and its dashpot adds
        // c times that along n (clamp at zero ignored: an upper bound)
        for (int j = 0; j < nc; ++j) {
          const int s = c.contact[j];
          const Index a = pa[c.k[s]], b = pb[c.k[s]];
          const double ma = mass[a], mb = mass[b];
          const double cd = law.dashpot(-c.gap[s], c.ra[s], c.rb[s], ma * mb / (ma + mb));
          double u[3];
          for (int q = 0; q < 3; ++q) u[q] = c.d[s][q] * c.n[s][q];
          acc[12] += cd * u[0] * u[0];
          acc[13] += cd * u[1] * u[1];
          acc[14] += cd * u[2] * u[2];
          acc[15] += cd * u[0] * u[1];
          acc[16] += cd * u[0] * u[2];
          acc[17] += cd * u[1] * u[2];
        }
      }
    }
#if defined(__SSE2__)
    if (stream) _mm_sfence();  // the streamed records, visible to the particle pass's threads
#endif
    block_acc = acc;
  });
  if constexpr (kWet) {
    if (tot[11] > 0) settle_bridge_events();
  }
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) sigma(r, c) = tot[3 * r + c];
  friction += tot[9];
  viscous += tot[10];
  viscous_modulus_.setZero();
  if (need_eta) {
    const double iv = 1.0 / cell.volume();
    for (int k = 0; k < 3; ++k) viscous_modulus_(k, k) = tot[12 + k] * iv;
    viscous_modulus_(0, 1) = viscous_modulus_(1, 0) = tot[15] * iv;
    viscous_modulus_(0, 2) = viscous_modulus_(2, 0) = tot[16] * iv;
    viscous_modulus_(1, 2) = viscous_modulus_(2, 1) = tot[17] * iv;
  }
  if (need_stress || need_power) {
    stress_now_ = sigma / cell.volume();
    if (need_power) energy.boundary_work += -(sigma.cwiseProduct(L)).sum() * step;
  }
}

template <class Law>
void Scene::wall_forces(const Law& law, double& dissipation) {
  const Index nw = wall_contacts.size();
  if (nw == 0) {
    walls.force.fill(0.0);
    return;
  }
  const bool need_eta = control.any_stress() && law.beta > 0;
  // wall forces (6), viscous work, dashpot coefficients summed per axis (3)
  auto body = [&](Index k, std::array<double, 10>& acc) {
    const Index i = wall_contacts.particle[k];
    const int wall = wall_contacts.wall[k];
    const int ax = wall / 2;
    const bool lower = (wall % 2 == 0);
    const double xi = p.pos[3 * i + ax];
    const double dist = lower ? xi - walls.lo[ax] : walls.hi[ax] - xi;
    const double gap = dist - p.radius[i];
    if (gap >= 0.0) {
      wall_contacts.fn[k] = 0.0;
      return;
    }
    const double sgn = lower ? 1.0 : -1.0;
    const double vw = lower ? walls.vlo[ax] : walls.vhi[ax];
    const double vrel = sgn * (p.vel[3 * i + ax] - vw);  // separating speed
    const contact::NormalResponse nr = law.normal(-gap, -vrel, p.radius[i], kWallRadius, p.mass[i]);
    wall_contacts.fn[k] = nr.force;
    acc[wall] += nr.force;
    acc[6] += (nr.force - nr.elastic) * (-vrel) * eval_dt_;
    if (need_eta) acc[7 + ax] += law.dashpot(-gap, p.radius[i], kWallRadius, p.mass[i]);
  };
  const auto tot = block_sum<10>(nw, body);
  for (int q = 0; q < 6; ++q) walls.force[q] = tot[q];
  dissipation += tot[6];
  // a strain rate r of axis k moves each of its walls in at r w / 2: the dashpots of the spheres
  // touching them push back at once, sigma_k = (F_lo + F_hi) / (2 A), by c r w / (4 A) each
  viscous_modulus_.setZero();
  if (need_eta) {
    for (int k = 0; k < 3; ++k)
      viscous_modulus_(k, k) = tot[7 + k] * (walls.hi[k] - walls.lo[k]) / (4.0 * walls.area(k));
  }
}

void Scene::compute_forces() {
  auto with_contact = [&](const auto& law) {
    if (wet.active()) {
      wet.visit([&](const auto& cap) { pair_forces(law, cap, energy.friction, energy.viscous); });
    } else {
      pair_forces(law, NoCapillary{}, energy.friction, energy.viscous);
    }
    if (!periodic) wall_forces(law, energy.viscous);
  };
  if (model == ContactModel::kLinear)
    with_contact(linear);
  else
    with_contact(hertz);
}

void Scene::settle_bridge_events() {
  // Serial, in pair order (deterministic): liquid of broken bridges goes back to the two
  // particles; new contacts take half of each particle's free liquid into a bridge.
  auto& res = wet.reservoir;
  bool grew = false;
  for (Index k = 0; k < pairs.size(); ++k) {
    if (!(pairs.flags[k] & kEvent)) continue;
    pairs.flags[k] &= static_cast<std::uint8_t>(~kEvent);
    const Index a = pairs.a[k], b = pairs.b[k];
    if (pairs.volume[k] > 0.0 && !(pairs.flags[k] & kBridge)) {
      res[a] += 0.5 * pairs.volume[k];
      res[b] += 0.5 * pairs.volume[k];
      pairs.volume[k] = 0.0;
    } else if (!(pairs.flags[k] & kBridge)) {
      const double v = 0.5 * (res[a] + res[b]);
      if (v > 0.0 && v >= wet.min_bridge_volume) {
        res[a] *= 0.5;
        res[b] *= 0.5;
        pairs.volume[k] = v;
        pairs.flags[k] |= kBridge;
        grew = true;
      }
    }
  }
  if (grew) update_range();
}

void Scene::settle_bridge_shapes() {
  if (!shapes_stale_) return;
  shapes_stale_ = false;
  if (!wet.active() || !pairs.wet) return;
  const bool by_suction = wet.by_suction();
  const double suction = shapes_suction_;  // the last step's (the flags are its)
  const Index np = pairs.size();
  const bool have_memos = memos_.size() == static_cast<size_t>(np);
  wet.visit([&](const auto& cap) {
    using Cap = std::decay_t<decltype(cap)>;
#pragma omp parallel for schedule(static) if (np > kReduceBlock)
    for (Index k = 0; k < np; ++k) {
      double vol = 0.0, f1 = 0.0, f2 = 0.0;
      if (pairs.flags[k] & kBridge) {
        const double ra = p.radius[pairs.a[k]], rb = p.radius[pairs.b[k]];
        // (the force loop's gap, to the bit: the same |d| and the same subtractions)
        const double gap = std::sqrt(branch(k).squaredNorm()) - ra - rb;
        capillary::Bridge br;
        if constexpr (capillary::has_volume_force<Cap>::value)
          br = cap.eval(ra, rb, gap, pairs.volume[k]);  // (the volume: state, as it stands)
        else if constexpr (std::is_same_v<Cap, capillary::YoungLaplaceTable>)
          br = cap.eval_dem(ra, rb, gap, suction);  // the slot path's bits (its fields)
        else if (have_memos)  // the step's own evaluation, when the memo still holds it
          br = capillary::eval_memo(cap, ra, rb, gap, suction, memos_[static_cast<size_t>(k)]);
        else
          br = cap.eval(ra, rb, gap, suction);
        if (br.exists) vol = br.volume, f1 = br.filling1, f2 = br.filling2;
      }
      if (by_suction) pairs.volume[k] = vol;
      pairs.filling[2 * k] = f1;
      pairs.filling[2 * k + 1] = f2;
    }
  });
}

double Scene::bridge_reach() const {
  // Widest rupture distance any pair of this scene can have now.
  double reach = 0.0;
  if (!wet.active()) return reach;
  if (wet.by_suction()) {
    double rmin = 1e300, rmax = 0.0;
    for (Index i = 0; i < p.n; ++i) {
      rmin = std::min(rmin, p.radius[i]);
      rmax = std::max(rmax, p.radius[i]);
    }
    const double s = wet.suction;
    wet.visit([&](const auto& cap) {
      reach = std::max({cap.rupture_distance(rmax, rmax, s), cap.rupture_distance(rmin, rmax, s),
                        cap.rupture_distance(rmin, rmin, s)});
    });
  } else {
    wet.visit([&](const auto& cap) {
      for (Index k = 0; k < pairs.size(); ++k)
        if (pairs.flags[k] & kBridge)
          reach = std::max(reach, cap.rupture_distance(p.radius[pairs.a[k]], p.radius[pairs.b[k]],
                                                       pairs.volume[k]));
      // the most a new bridge could hold: all the free liquid of its two particles
      double vmax = 0.0;
      for (double v : wet.reservoir) vmax = std::max(vmax, v);
      double rmax = 0.0;
      for (Index i = 0; i < p.n; ++i) rmax = std::max(rmax, p.radius[i]);
      if (vmax > 0) reach = std::max(reach, cap.rupture_distance(rmax, rmax, 2.0 * vmax));
    });
  }
  return std::isfinite(reach) ? reach : 0.0;
}

void Scene::update_range() {
  // a narrower range needs no rebuild (the list is a superset); a wider one does
  const double range = std::max(user_range, 1.001 * bridge_reach());
  if (range > nparams.range) force_rebuild_ = true;
  nparams.range = range;
}

// ---------------------------------------------------------------------------------------------
// Integration

// One pass over the particles per step. `finish` ends the current step: each particle sums
// its pair slots in pair order (a-side pairs, then b-side pairs in increasing pair order), adds
// Cundall's local damping, and takes the second half kick of `kick` dt. `start` begins the next
// step: first half kick, drift (with the affine field of the cell), stability checks, and the
// largest displacement since the last neighbour build. Fusing the two halves reads and writes
// each particle once per step instead of three times (and costs one parallel region, not three).
void Scene::particle_pass(bool finish, double kick, bool start) {
  const double alpha = local_damping;
  const double half_f = kick * dt;  // second half kick (finish)
  const double half = 0.5 * dt;     // first half kick (start)
  const bool rot = rotations;
  const bool track_f = finish && track_energy && alpha > 0;
  if (track_f) {
    damp_force_.resize(static_cast<size_t>(3 * p.n));
    damp_torque_.resize(static_cast<size_t>(3 * p.n));
    damp_work_.resize(static_cast<size_t>(p.n));
  }
  // (after the resize: a finishing half that starts tracking feeds the next start, as before)
  const bool track_s = start && track_energy && local_damping > 0 && !damp_force_.empty();
  if (track_s) kick_work_.resize(static_cast<size_t>(2 * p.n));
  const Mat3 L = cell.L;
  const bool affine = periodic && !L.isZero(0.0);
  // the cell after this step's drift, and the deformation since the last build
  Mat3 hn = cell.h;
  if (start && periodic) hn += dt * L * cell.h;
  Mat3 F = Mat3::Identity();
  if (periodic) F = hn * h_at_build_.inverse();
  const bool deformed = periodic && !(F - Mat3::Identity()).isZero(0.0);
  const bool have_ref = start && pos_at_build_.size() == p.pos.size();
  int bad = 0;
  double disp2 = 0.0;
  constexpr Index kPrefetch = 16;
  const Index nb_list = static_cast<Index>(pairs.b_list.size());
  // The middle of a run (the end of one step and the start of the next, both half kicks half a
  // step, no energy books): per block, the sums, then the damping and both half kicks lane by
  // lane across the block's particles (kick.hpp), then the drifts. The same operations as the
  // per-particle code, so the same bits.
  const bool fused =
      lane_kicks && finish && start && half_f == half && half_f != 0.0 && !track_f && !track_s;
  constexpr Index kBlock = kick::kKickBlock;
  if (fused) ++lane_steps;
  pair_sums::Sources src{};
  if (fused) {
    src.mass = p.mass.data();
    for (int q = 0; q < 3; ++q) src.gravity[q] = gravity[q];
    src.a_start = pairs.a_start.data();
    src.b_start = pairs.b_start.data();
    src.b_list = pairs.b_list.data();
    src.nb_list = nb_list;
    src.out = pairs.out.data();
    if (!periodic) {
      src.wall_start = wall_contacts.start.data();
      src.wall = wall_contacts.wall.data();
      src.wall_fn = wall_contacts.fn.data();
    }
  }
  const Index nblocks = (p.n + kBlock - 1) / kBlock;
  // (blocks two at a time, 512 particles, to whichever thread is free, as the pair loop's
  // blocks (block_sum_ranges); each particle's outputs are its own, and a maximum is exact in
  // any order: the same bits)
#pragma omp parallel for schedule(dynamic, 2) reduction(max : bad, disp2) if (p.n > kReduceBlock)
  for (Index blk = 0; blk < nblocks; ++blk) {
    const Index i0 = blk * kBlock, i1 = std::min(p.n, i0 + kBlock);
    // The pair slots' forces and torques on particle i, in pair order, and its walls' forces.
    auto sums = [&](Index i, Vec3& f, Vec3& t) WETDEM_INLINE {
      f = p.mass[i] * gravity;
      t = Vec3::Zero();
      for (Index e = pairs.a_start[i]; e < pairs.a_start[i + 1]; ++e) {
        const PairOut& o = pairs.out[e];
        f -= o.f();
        t -= o.arm[0] * o.c();
      }
      for (Index q = pairs.b_start[i]; q < pairs.b_start[i + 1]; ++q) {
        const Index e = pairs.b_list[q];
        // the b-side slots are scattered: fetch the one kPrefetch entries ahead (about two
        // particles on) while this one is summed
        if (q + kPrefetch < nb_list) __builtin_prefetch(&pairs.out[pairs.b_list[q + kPrefetch]]);
        const PairOut& o = pairs.out[e];
        f += o.f();
        t -= o.arm[1] * o.c();
      }
      if (!periodic) {
        for (Index q = wall_contacts.start[i]; q < wall_contacts.start[i + 1]; ++q)
          f += wall_contacts.fn[q] * wall_normal(wall_contacts.wall[q]);
      }
    };
    // Drift of particle i at velocity v (after the first half kick), its checks, and its
    // displacement since the last neighbour build.
    auto drift = [&](Index i, const Vec3& v) WETDEM_INLINE {
      Vec3 x = load3(p.pos.data(), i);
      const Vec3 dx = dt * (affine ? Vec3(v + L * x) : v);
      x += dx;
      store3(p.pos.data(), i, x);
      if (!x.allFinite() || !v.allFinite()) {
        bad = std::max(bad, 2);
      } else if ((dt * v).squaredNorm() > 0.25 * p.radius[i] * p.radius[i]) {
        bad = std::max(bad, 1);
      }
      if (have_ref) {
        Vec3 ref = load3(pos_at_build_.data(), i);
        if (deformed) ref = F * ref;
        disp2 = std::max(disp2, (x - ref).squaredNorm());
      }
    };
    if (fused) {
      alignas(64) double cm[3 * kBlock], ci[3 * kBlock];
      pair_sums::sum_block(src, i0, i1, p.force.data(), p.torque.data());
      for (Index i = i0; i < i1; ++i) {
        const double a = half_f * p.inv_mass[i], b = half_f * p.inv_inertia[i];
        for (int q = 0; q < 3; ++q) {
          cm[3 * (i - i0) + q] = a;
          ci[3 * (i - i0) + q] = b;
        }
      }
      const Index m = 3 * (i1 - i0);
      double *fb = p.force.data() + 3 * i0, *tb = p.torque.data() + 3 * i0;
      double *vb = p.vel.data() + 3 * i0, *wb = p.omega.data() + 3 * i0;
      if (alpha > 0)
        rot ? kick::damp_and_kick_block<true, true>(m, alpha, cm, ci, fb, tb, vb, wb)
            : kick::damp_and_kick_block<true, false>(m, alpha, cm, ci, fb, tb, vb, wb);
      else
        rot ? kick::damp_and_kick_block<false, true>(m, alpha, cm, ci, fb, tb, vb, wb)
            : kick::damp_and_kick_block<false, false>(m, alpha, cm, ci, fb, tb, vb, wb);
      for (Index i = i0; i < i1; ++i) drift(i, load3(p.vel.data(), i));
      continue;
    }
    for (Index i = i0; i < i1; ++i) {
      if (finish) {
        Vec3 f, t;
        sums(i, f, t);
        const Vec3 vi = load3(p.vel.data(), i), wi = load3(p.omega.data(), i);
        Vec3 fd = Vec3::Zero(), td = Vec3::Zero();  // damping force and torque
        if (alpha > 0) {
          // -alpha |f| sign(v), 0 where v = 0 (the same bits as the product with +-1),
          // without a branch on the sign of a velocity component, which the core cannot
          // predict
          for (int c = 0; c < 3; ++c) {
            fd[c] = damping_term(alpha * std::abs(f[c]), vi[c]);
            td[c] = rot ? damping_term(alpha * std::abs(t[c]), wi[c]) : 0.0;
          }
          f += fd;
          t += td;
        }
        store3(p.force.data(), i, f);
        store3(p.torque.data(), i, t);
        const Vec3 vn = vi + (half_f * p.inv_mass[i]) * f;
        const Vec3 wn = wi + (half_f * p.inv_inertia[i]) * t;
        if (half_f != 0.0) {
          store3(p.vel.data(), i, vn);
          if (rot) store3(p.omega.data(), i, wn);
        }
        if (track_f) {
          // The damping force acts in this half kick and the next: its work in each is
          // (dt/2) F_d . (mean velocity over that kick); this one is booked now, the next one
          // in the start of the next step, so the books close to round-off.
          damp_work_[i] =
              half_f * (fd.dot(0.5 * (vi + vn)) + (rot ? td.dot(0.5 * (wi + wn)) : 0.0));
          store3(damp_force_.data(), i, fd);
          store3(damp_torque_.data(), i, td);
        }
      }
      if (start) {
        const Vec3 v0 = load3(p.vel.data(), i);
        const Vec3 v = v0 + (half * p.inv_mass[i]) * load3(p.force.data(), i);
        store3(p.vel.data(), i, v);
        if (rot) {
          const Vec3 w0 = load3(p.omega.data(), i);
          const Vec3 w = w0 + (half * p.inv_inertia[i]) * load3(p.torque.data(), i);
          store3(p.omega.data(), i, w);
          if (track_s) kick_work_[2 * i] = half * load3(damp_torque_.data(), i).dot(0.5 * (w0 + w));
        }
        if (track_s)
          kick_work_[2 * i + 1] = half * load3(damp_force_.data(), i).dot(0.5 * (v0 + v));
        drift(i, v);
      }
    }
  }
  if (track_f) {  // damping dissipation, summed in fixed blocks (thread-count independent)
    double dd = 0.0;
    for (Index b = 0; b < n_blocks(p.n); ++b) {
      double acc = 0.0;
      const Index e = std::min(p.n, (b + 1) * kReduceBlock);
      for (Index i = b * kReduceBlock; i < e; ++i) acc -= damp_work_[i];
      dd += acc;
    }
    energy.local_damping += dd;
  }
  if (!start) return;
  if (track_s) {  // diagnostics only, in particle order
    double work = 0;
    for (Index i = 0; i < p.n; ++i) {
      if (rot) work += kick_work_[2 * i];
      work += kick_work_[2 * i + 1];
    }
    energy.local_damping -= work;
  }
  max_disp2_ = have_ref ? disp2 : std::numeric_limits<double>::infinity();
  if (periodic) {
    cell.h = hn;
  } else {
    walls.lo += dt * walls.vlo;
    walls.hi += dt * walls.vhi;
  }
  if (bad) {
    Index who = -1;
    for (Index i = 0; i < p.n && who < 0; ++i) {
      const Vec3 v = load3(p.vel.data(), i);
      if (!load3(p.pos.data(), i).allFinite() || !v.allFinite() ||
          (dt * v).squaredNorm() > 0.25 * p.radius[i] * p.radius[i])
        who = i;
    }
    error = (bad == 2 ? "non-finite position or velocity of particle "
                      : "particle moved more than half its radius in one step: particle ") +
            std::to_string(who) +
            " (the integration is unstable: a time step too large for the contacts, or forces "
            "exploding; restore_last_good, then set a smaller Scene.timestep or lower the load)";
  }
}

void Scene::apply_control() {
  Vec3 measured = Vec3::Zero();
  if (control.any_stress()) {
    if (periodic) {
      measured = stress_now_.diagonal();
    } else {
      measured = wall_stress();
    }
  }
  // The dashpots answer a strain rate at once: sigma_k = sigma_elastic + sum_j H_kj r_j (H =
  // viscous_modulus_). A proportional servo r_k = g_k (target - sigma_k) / s_k then maps the
  // rates of one step to -(g_k / s_k) H_kj r_j in the next, an oscillation that grows where
  // the spectral radius of that map passes 1: a packing with restitution 0.5 stayed agitated
  // at twice its target stress (tests/test_dashpot_stability.py). Each stress-controlled axis's
  // gain is capped at 0.5 s_k / sum_j |H_kj| over the stress-controlled axes j, which bounds
  // the radius by 1/2 (Gershgorin). Without a dashpot H = 0 and nothing changes.
  std::array<double, 3> cap{kNoCap, kNoCap, kNoCap};
  if (servo_viscous_cap && !viscous_modulus_.isZero(0.0)) {
    bool bound = false;
    for (int k = 0; k < 3; ++k) {
      const AxisControl& ax = control.axis[k];
      if (ax.mode != AxisControl::kStress) continue;
      double row = 0.0;
      for (int j = 0; j < 3; ++j)
        if (control.axis[j].mode == AxisControl::kStress) row += std::abs(viscous_modulus_(k, j));
      if (row > 0) cap[k] = 0.5 * ax.stress_scale / row;
      bound = bound || cap[k] < ax.gain;
    }
    if (bound) ++servo_capped_steps;
  }
  for (int k = 0; k < 3; ++k) {
    control.axis[k].integrate(measured[k], dt, cap[k]);
    const double rate = control.axis[k].rate(measured[k], cap[k]);
    if (periodic) {
      cell.L(k, k) = -rate;
    } else {
      const double w = walls.hi[k] - walls.lo[k];
      walls.vlo[k] = 0.5 * rate * w;
      walls.vhi[k] = -0.5 * rate * w;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Neighbours

bool Scene::needs_rebuild() const {
  const double skin = nparams.skin;
  Mat3 F = Mat3::Identity();
  if (periodic) F = cell.h * h_at_build_.inverse();
  const double dmax = std::sqrt(max_disp2_);  // measured during the drift
  const double strain = periodic ? (F - Mat3::Identity()).norm() * max_cut_ : 0.0;
  if (2.0 * dmax + strain >= skin) return true;
  if (!periodic) {
    const double wd = std::max((walls.lo - lo_at_build_).cwiseAbs().maxCoeff(),
                               (walls.hi - hi_at_build_).cwiseAbs().maxCoeff());
    if (dmax + wd >= skin) return true;
  }
  return false;
}

void Scene::rebuild() {
  force_rebuild_ = false;
  PairTable fresh;
  fresh.wet = wet.active();
  last_stats = build_pairs(p, periodic, cell, nparams, fresh);  // (may throw: old table intact)
  pairs.release_outputs();
  fresh.resize_state(fresh.size());
  const auto orphans = carry_history(pairs, fresh);
  if (!orphans.empty() && !wet.by_suction() && wet.active()) {
    for (Index q : orphans) {  // out of range (should not happen): keep the liquid
      wet.reservoir[pairs.a[q]] += 0.5 * pairs.volume[q];
      wet.reservoir[pairs.b[q]] += 0.5 * pairs.volume[q];
    }
  }
  pairs = std::move(fresh);  // frees the old table before the outputs are allocated
  pairs.resize_outputs(pairs.size());
  if (!periodic) {
    for (Index i = 0; i < p.n; ++i) {
      for (int k = 0; k < 3; ++k) {
        const double xk = p.pos[3 * i + k];
        if (xk < walls.lo[k] - p.radius[i] || xk > walls.hi[k] + p.radius[i]) {
          error = "particle " + std::to_string(i) + " left the wall box along axis " +
                  std::to_string(k) +
                  " (walls too soft for the load, or a time step too large: set a smaller "
                  "Scene.timestep)";
          break;
        }
      }
      if (!error.empty()) break;
    }
    build_wall_candidates(p, walls, nparams, wall_contacts);
  }
  pos_at_build_ = p.pos;
  h_at_build_ = cell.h;
  lo_at_build_ = walls.lo;
  hi_at_build_ = walls.hi;
  double rmax = 0;
  for (Index i = 0; i < p.n; ++i) rmax = std::max(rmax, p.radius[i]);
  max_cut_ = 2.0 * rmax + nparams.range + nparams.skin;
  ++rebuilds;
}

// ---------------------------------------------------------------------------------------------
// Run loop

std::string Scene::step_strain_error() const {
  // the strain per step of the rates the next drift uses: dt |L_ij| (periodic), dt |rate_k|
  // with rate_k = (v_lo - v_hi) / w_k (walls)
  double worst = 0.0;
  int axis = 0;
  for (int k = 0; k < 3; ++k) {
    double r = 0.0;
    if (periodic) {
      for (int j = 0; j < 3; ++j) r = std::max(r, std::abs(cell.L(k, j)));
    } else {
      const double w = walls.hi[k] - walls.lo[k];
      r = std::abs(walls.vlo[k] - walls.vhi[k]) / w;
    }
    if (!(r * dt <= worst)) worst = r * dt, axis = k;  // (a NaN rate is the worst)
  }
  if (worst <= max_step_strain) return {};
  const AxisControl& a = control.axis[static_cast<size_t>(axis)];
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "boundary strain rate %g 1/s along axis %d is %g strain per step (time step "
                "%g s), above the run's limit %g per step: %s",
                worst / dt, axis, worst, dt, max_step_strain,
                a.mode == AxisControl::kStress
                    ? "the stress servo runs away (lower its gain or max_rate, or the target)"
                    : "lower the strain rate (or the time step)");
  return buf;
}

std::string Scene::domain_error(double rmax) const {
  char buf[400];
  if (periodic) {
    const double det = cell.h.determinant();
    if (!cell.h.allFinite() || !(det > 0)) {
      std::snprintf(buf, sizeof buf,
                    "the periodic cell %s (cell vectors non-finite or inverted: det h = %g "
                    "m^3): the boundary was strained too far",
                    cell.h.allFinite() ? "inverted" : "blew up", det);
      return buf;
    }
    return {};
  }
  for (int k = 0; k < 3; ++k) {
    const double w = walls.hi[k] - walls.lo[k];
    if (!(w >= 2.0 * rmax)) {  // (NaN too)
      std::snprintf(buf, sizeof buf,
                    "the walls along axis %d %s: %g m apart (lower %g m, upper %g m), %s the "
                    "largest sphere diameter %g m; the box collapsed (strain rate too high for "
                    "the run, or a stress target the sample cannot carry)",
                    k, w <= 0 ? "passed through each other" : "closed in on the spheres", w,
                    walls.lo[k], walls.hi[k], w <= 0 ? "and below" : "below", 2.0 * rmax);
      return buf;
    }
  }
  return {};
}

std::string Scene::cell_size_error(double rmax) const {
  if (!periodic) return {};
  const Vec3 w = cell.widths();
  const double cut = 2.0 * rmax + nparams.range + nparams.skin;
  for (int k = 0; k < 3; ++k) {
    if (w[k] >= 2.0 * cut) continue;
    const bool reach = nparams.range > 2.0 * rmax || nparams.skin > 2.0 * rmax;
    char buf[600];
    std::snprintf(buf, sizeof buf,
                  "periodic cell too small: width %g m along cell vector %d is below twice the "
                  "largest interaction distance, 2 x %g m = %g m (largest diameter %g m + "
                  "interaction range %g m + skin %g m); %s",
                  w[k], k, cut, 2.0 * cut, 2.0 * rmax, nparams.range, nparams.skin,
                  reach ? "the interaction range (bridge rupture distance or interaction_range) "
                          "or the skin is too large for the cell"
                        : "the cell shrank too far (compression too fast, or a stress target the "
                          "sample cannot carry), or it holds too few particles");
    return buf;
  }
  return {};
}

Index Scene::run(Index n) {
  error.clear();
  error_step = -1;
  double rmax = 0;
  for (Index i = 0; i < p.n; ++i) rmax = std::max(rmax, p.radius[i]);
  // a failure found between steps (before the next drift): the run returns the steps done
  auto stop = [&](std::string why, Index done) {
    error = std::move(why);
    error_step = step_count;
    return done;
  };
  if (!forces_valid_) {
    // Forces of the current state, without advancing the tangential springs or the
    // dissipation books: evaluating a state twice must not change it (invalidation is neutral).
    eval_dt_ = 0.0;
    if (auto e = domain_error(rmax); !e.empty()) return stop(std::move(e), 0);
    if (auto e = cell_size_error(rmax); !e.empty()) return stop(std::move(e), 0);
    try {
      rebuild();
    } catch (const std::exception& e) {  // (the old pair table is intact)
      return stop(e.what(), 0);
    }
    compute_forces();
    particle_pass(true, 0.0, false);
    apply_control();
    forces_valid_ = true;
  }
  eval_dt_ = dt;
  if (n <= 0) return 0;
  if (auto e = step_strain_error(); !e.empty()) return stop(std::move(e), 0);
  auto t0 = Clock::now();
  particle_pass(false, 0.0, true);  // first half kick and drift of the first step
  if (timing) timers.integration += seconds_since(t0);
  for (Index s = 0; s < n; ++s) {
    t0 = Clock::now();
    if (error.empty()) error = domain_error(rmax);  // after the drift of this step
    if (!error.empty()) {
      error_step = step_count;
      return s;
    }
    if (force_rebuild_ || needs_rebuild()) {
      error = cell_size_error(rmax);
      if (error.empty()) {
        try {
          rebuild();
        } catch (const std::exception& e) {
          error = e.what();
        }
      }
      if (error.empty() && check_stability) {
        const double dtc = critical_timestep();
        if (dt > dtc) {
          char buf[240];
          std::snprintf(buf, sizeof buf,
                        "time step %.4g s exceeds the stability limit %.4g s of the current "
                        "contact network (contacts stiffened under load); set a smaller "
                        "Scene.timestep (after restore_last_good) or lower the load",
                        dt, dtc);
          error = buf;
        }
      }
      if (!error.empty()) {
        error_step = step_count;
        return s;
      }
    }
    if (timing) timers.neighbours += seconds_since(t0), t0 = Clock::now();
    compute_forces();
    if (timing) timers.forces += seconds_since(t0), t0 = Clock::now();
    if (track_energy && !periodic) {
      double pw = 0;
      for (int k = 0; k < 3; ++k)
        pw += walls.force[2 * k] * walls.vlo[k] - walls.force[2 * k + 1] * walls.vhi[k];
      energy.boundary_work += pw * dt;
    }
    // the servo reads this step's stress; the second half kick does not depend on it
    apply_control();
    ++step_count;
    time += dt;
    // the rates of the next drift (a servo's, set just now) checked before it: the step is
    // finished and the run stops before drifting on
    const bool more = s + 1 < n;
    std::string fast = more ? step_strain_error() : std::string();
    // second half kick of this step, fused with the first half kick and drift of the next
    particle_pass(true, 0.5, more && fast.empty());
    if (timing) timers.integration += seconds_since(t0);
    if (!fast.empty()) return stop(std::move(fast), s + 1);
  }
  return n;
}

// ---------------------------------------------------------------------------------------------
// Diagnostics

Mat3 Scene::love_stress(int part) const {
  const Index np = pairs.size();
  const bool wet_pairs = !pairs.cap_force.empty();
  auto tot = block_sum<9>(np, [&](Index k, std::array<double, 9>& acc) {
    if (part == 2 && !wet_pairs) return;  // no capillary forces in a dry scene
    const Vec3 d = branch(k);
    Vec3 f = pairs.out[k].f();
    if (wet_pairs) {
      const Vec3 fc = (-pairs.cap_force[k] / d.norm()) * d;  // capillary force on b
      f = (part == 2) ? fc : (part == 1 ? Vec3(f - fc) : f);
    }
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) acc[3 * r + c] += f[r] * d[c];
  });
  Mat3 s;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) s(r, c) = tot[3 * r + c];
  if (!periodic && part != 2) {
    // sphere-wall contacts: force on the sphere times the arm from its centre to the contact
    // point on the wall plane, fn * dist n (x) n (compression positive)
    for (Index k = 0; k < wall_contacts.size(); ++k) {
      const double fn = wall_contacts.fn[k];
      if (fn == 0) continue;
      const Index i = wall_contacts.particle[k];
      const int wall = wall_contacts.wall[k], ax = wall / 2;
      const double xi = p.pos[3 * i + ax];
      const double dist = (wall % 2 == 0) ? xi - walls.lo[ax] : walls.hi[ax] - xi;
      s(ax, ax) += fn * dist;
    }
  }
  return s / volume();
}

Mat3 Scene::boundary_stress() const {
  Mat3 s = Mat3::Zero();
  if (!periodic) {
    // Mean-stress theorem: sigma = -(1/V) sum_c F_c (x) x_c over the sphere-wall contacts, F_c
    // the force of the wall on the sphere, x_c the contact point on the wall plane (measured
    // from the box centre). Moments of uneven wall loads give the off-diagonal terms.
    const Vec3 mid = 0.5 * (walls.lo + walls.hi);
    for (Index k = 0; k < wall_contacts.size(); ++k) {
      const double fn = wall_contacts.fn[k];
      if (fn == 0) continue;
      const Index i = wall_contacts.particle[k];
      const int wall = wall_contacts.wall[k], ax = wall / 2;
      Vec3 xc = load3(p.pos.data(), i) - mid;
      xc[ax] = ((wall % 2 == 0) ? walls.lo[ax] : walls.hi[ax]) - mid[ax];
      s.row(ax) -= fn * wall_normal(wall)[ax] * xc.transpose();
    }
    return s / volume();
  }
  // Traction across the cell faces: sum of the forces of the pairs whose branch crosses the
  // periodic boundary, sigma = (1/V) sum f (x) (h c), c = signed number of faces crossed.
  const Mat3 h = cell.h, hinv = cell.inverse();
  auto tot = block_sum<9>(pairs.size(), [&](Index k, std::array<double, 9>& acc) {
    const Index a = pairs.a[k], b = pairs.b[k];
    const Vec3 sa = hinv * load3(p.pos.data(), a);
    const Vec3 sb = hinv * load3(p.pos.data(), b) +
                    Vec3(pairs.shift[3 * k], pairs.shift[3 * k + 1], pairs.shift[3 * k + 2]);
    Vec3 c;
    for (int q = 0; q < 3; ++q) c[q] = std::floor(sb[q]) - std::floor(sa[q]);
    if (c.isZero(0.0)) return;
    const Vec3 l = h * c, f = pairs.out[k].f();
    for (int r = 0; r < 3; ++r)
      for (int q = 0; q < 3; ++q) acc[3 * r + q] += f[r] * l[q];
  });
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) s(r, c) = tot[3 * r + c];
  return s / volume();
}

Vec3 Scene::wall_stress() const {
  Vec3 s = Vec3::Zero();
  for (int k = 0; k < 3; ++k)
    s[k] = 0.5 * (walls.force[2 * k] + walls.force[2 * k + 1]) / walls.area(k);
  return s;
}

Energy Scene::energies() const {
  Energy e = energy;
  const auto kin = block_sum<2>(p.n, [&](Index i, std::array<double, 2>& acc) {
    acc[0] += 0.5 * p.mass[i] * load3(p.vel.data(), i).squaredNorm();
    acc[1] += 0.5 * p.inertia[i] * load3(p.omega.data(), i).squaredNorm();
  });
  e.kinetic_translational = kin[0];
  e.kinetic_rotational = kin[1];
  auto elastic = [&](const auto& law) {
    auto el = block_sum<2>(pairs.size(), [&](Index k, std::array<double, 2>& acc) {
      if (!(pairs.flags[k] & kInContact)) return;
      const Index a = pairs.a[k], b = pairs.b[k];
      const Vec3 d = branch(k);
      const double ov = p.radius[a] + p.radius[b] - d.norm();
      if (ov <= 0) return;
      acc[0] += law.normal_energy(ov, p.radius[a], p.radius[b]);
      const double kt = law.kt(ov, p.radius[a], p.radius[b]);
      if (kt > 0) acc[1] += load3(pairs.shear.data(), k).squaredNorm() / (2.0 * kt);
    });
    double wall_e = 0;
    if (!periodic) {
      for (Index k = 0; k < wall_contacts.size(); ++k) {
        const Index i = wall_contacts.particle[k];
        const double ov = wall_overlap(k);
        if (ov > 0) wall_e += law.normal_energy(ov, p.radius[i], kWallRadius);
      }
    }
    e.elastic_normal = el[0] + wall_e;
    e.elastic_tangential = el[1];
  };
  if (model == ContactModel::kLinear)
    elastic(linear);
  else
    elastic(hertz);
  return e;
}

template <class Law>
Scene::Gershgorin Scene::gershgorin(const Law& law) const {
  // Upper bound of the highest angular frequency of the linearised system (Gershgorin circles
  // of M^-1/2 K M^-1/2): w^2 <= max_i sum_c k_c (1/m_i + 1/sqrt(m_i m_j)), with k_c the larger
  // of the normal stiffness and the tangential one raised by the rotational coupling (3.5 kt
  // for solid spheres: 1 + m R^2 / I). With dashpots, the same rows of the normal stiffnesses
  // alone (the modes they damp), K_i, and of the dashpots, C_i (M^-1/2 C M^-1/2).
  const double rot_factor = rotations ? 3.5 : 1.0;
  const size_t n = static_cast<size_t>(p.n);
  const bool damped = law.beta > 0;
  std::vector<double> w2(n, 0.0), kr, cr;
  if (damped) kr.assign(n, 0.0), cr.assign(n, 0.0);
  for (Index k = 0; k < pairs.size(); ++k) {
    const Index a = pairs.a[k], b = pairs.b[k];
    const Vec3 d = branch(k);
    const double ov = p.radius[a] + p.radius[b] - d.norm();
    if (ov <= 0) continue;
    const double kn = law.kn_at(ov, p.radius[a], p.radius[b]);
    const double kc = std::max(kn, rot_factor * law.kt(ov, p.radius[a], p.radius[b]));
    const double g = std::sqrt(p.mass[a] * p.mass[b]);
    const double cross = kc / g;
    w2[a] += kc * p.inv_mass[a] + cross;
    w2[b] += kc * p.inv_mass[b] + cross;
    if (damped) {
      const double meff = p.mass[a] * p.mass[b] / (p.mass[a] + p.mass[b]);
      const double c = law.dashpot(ov, p.radius[a], p.radius[b], meff);
      kr[a] += kn * (p.inv_mass[a] + 1.0 / g);
      kr[b] += kn * (p.inv_mass[b] + 1.0 / g);
      cr[a] += c * (p.inv_mass[a] + 1.0 / g);
      cr[b] += c * (p.inv_mass[b] + 1.0 / g);
    }
  }
  if (!periodic) {
    for (Index k = 0; k < wall_contacts.size(); ++k) {
      const Index i = wall_contacts.particle[k];
      const double ov = wall_overlap(k);
      if (ov <= 0) continue;
      const double kn = law.kn_at(ov, p.radius[i], kWallRadius);
      w2[i] += kn * p.inv_mass[i];
      if (damped) {
        kr[i] += kn * p.inv_mass[i];
        cr[i] += law.dashpot(ov, p.radius[i], kWallRadius, p.mass[i]) * p.inv_mass[i];
      }
    }
  }
  Gershgorin out;
  for (size_t i = 0; i < n; ++i) out.w2 = std::max(out.w2, w2[i]);
  if (damped) {
    // Row i as one damped mode: w = sqrt(K_i), damping ratio z = C_i / (2 w) (exact for a
    // single contact; a barely touching Hertz contact, soft and relatively much damped, adds
    // little to either row), and leapfrog's limit 2 (sqrt(1 + z^2) - z) / w, written
    // without the cancellation at large z
    for (size_t i = 0; i < n; ++i) {
      if (!(kr[i] > 0)) continue;
      const double w = std::sqrt(kr[i]), z = cr[i] / (2.0 * w);
      out.dt_damped = std::min(out.dt_damped, 2.0 / (w * (std::sqrt(1.0 + z * z) + z)));
    }
  }
  return out;
}

double Scene::critical_timestep() const {
  // Leapfrog (the dashpot reading the half-step velocity) on a mode of frequency w and
  // damping ratio z is stable for w dt < 2 (sqrt(1 + z^2) - z): the bound of the damped
  // (normal) modes, and 2 / w of the highest mode of all (tangential and rotational modes
  // have no dashpot). Without a dashpot this is 2 / w (the same bits as before).
  const Gershgorin g = model == ContactModel::kLinear ? gershgorin(linear) : gershgorin(hertz);
  const double dtc = g.w2 > 0 ? 2.0 / std::sqrt(g.w2) : std::numeric_limits<double>::infinity();
  return std::min(dtc, g.dt_damped);
}

template <class Law>
Scene::Springs Scene::springs(const Law& law) const {
  // The stiffnesses and arms of the force loop (contact::evaluate: arms r - overlap / 2), at the
  // current positions: what the contacts would stiffen to if evaluated now.
  Springs s;
  const size_t np = static_cast<size_t>(pairs.size());
  s.kn.assign(np, 0.0), s.kt.assign(np, 0.0), s.arm_a.assign(np, 0.0), s.arm_b.assign(np, 0.0);
  for (Index k = 0; k < pairs.size(); ++k) {
    const Index a = pairs.a[k], b = pairs.b[k];
    const double ra = p.radius[a], rb = p.radius[b];
    const double ov = ra + rb - branch(k).norm();
    if (ov <= 0) continue;
    s.kn[k] = law.kn_at(ov, ra, rb);
    s.kt[k] = law.kt(ov, ra, rb);
    s.arm_a[k] = ra - 0.5 * ov;
    s.arm_b[k] = rb - 0.5 * ov;
  }
  if (!periodic) {
    for (Index k = 0; k < wall_contacts.size(); ++k) {
      const Index i = wall_contacts.particle[k];
      const double ov = wall_overlap(k);
      s.wall_particle.push_back(i);
      s.wall.push_back(wall_contacts.wall[k]);
      s.wall_kn.push_back(ov > 0 ? law.kn_at(ov, p.radius[i], kWallRadius) : 0.0);
    }
  }
  s.dt_damped = gershgorin(law).dt_damped;
  return s;
}

Scene::Springs Scene::contact_springs() const {
  return model == ContactModel::kLinear ? springs(linear) : springs(hertz);
}

std::tuple<Index, Index, double> Scene::first_coincident(double fraction) const {
  Index bi = -1, bj = -1;
  double bd = 0.0;
  for (Index k = 0; k < pairs.size(); ++k) {
    const Index a = pairs.a[k], b = pairs.b[k];
    const double dist = branch(k).norm();
    if (!(dist < fraction * std::min(p.radius[a], p.radius[b]))) continue;
    const Index i = std::min(a, b), j = std::max(a, b);
    if (bi < 0 || i < bi || (i == bi && j < bj)) bi = i, bj = j, bd = dist;
  }
  return {bi, bj, bd};
}

std::vector<double> Scene::resultant_forces() const {
  std::vector<double> out(static_cast<size_t>(3 * p.n));
#pragma omp parallel for schedule(static) if (p.n > kReduceBlock)
  for (Index i = 0; i < p.n; ++i) {
    Vec3 f = p.mass[i] * gravity;
    for (Index e = pairs.a_start[i]; e < pairs.a_start[i + 1]; ++e) f -= pairs.out[e].f();
    for (Index q = pairs.b_start[i]; q < pairs.b_start[i + 1]; ++q)
      f += pairs.out[pairs.b_list[q]].f();
    if (!periodic)
      for (Index q = wall_contacts.start[i]; q < wall_contacts.start[i + 1]; ++q)
        f += wall_contacts.fn[q] * wall_normal(wall_contacts.wall[q]);
    store3(out.data(), i, f);
  }
  return out;
}

double Scene::unbalanced_force_ratio() const {
  // mean |resultant force on particles| / mean |interaction force| (interactions carrying force)
  const auto res = resultant_forces();
  const auto r = block_sum<1>(
      p.n, [&](Index i, std::array<double, 1>& acc) { acc[0] += load3(res.data(), i).norm(); });
  const auto c = block_sum<2>(pairs.size(), [&](Index k, std::array<double, 2>& acc) {
    const double f = pairs.out[k].f().norm();
    if (f > 0) {
      acc[0] += f;
      acc[1] += 1;
    }
  });
  double fw = 0, nw = 0;
  for (Index k = 0; k < wall_contacts.size(); ++k)
    if (wall_contacts.fn[k] > 0) fw += wall_contacts.fn[k], nw += 1;
  const double nint = c[1] + nw;
  if (nint == 0 || p.n == 0) return std::numeric_limits<double>::quiet_NaN();
  return (r[0] / p.n) / ((c[0] + fw) / nint);
}

std::size_t Scene::step_bytes() const {
  std::size_t b = 0;
  auto add = [&b](const auto& v) { b += v.size() * sizeof(v[0]); };
  // particles: state, forces, constants, and the reference of the displacement check
  add(p.pos), add(p.vel), add(p.omega), add(p.force), add(p.torque);
  add(p.radius), add(p.mass), add(p.inv_mass), add(p.inv_inertia), add(pos_at_build_);
  // the pair table and its per-particle index
  add(pairs.a), add(pairs.b), add(pairs.shift), add(pairs.shear), add(pairs.flags);
  add(pairs.fn), add(pairs.out), add(pairs.cap_force), add(pairs.volume);
  add(pairs.a_start), add(pairs.b_start), add(pairs.b_list);
  // the bridge laws' per-pair memos (empty for the laws that do not use them)
  add(rupture_), add(table_slots_), add(memos_), add(volume_memos_);
  // sphere-wall contacts
  add(wall_contacts.particle), add(wall_contacts.wall), add(wall_contacts.fn);
  add(wall_contacts.start);
  return b;
}

}  // namespace wetdem
