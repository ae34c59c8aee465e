#include "neighbours.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#ifdef WETDEM_HAVE_OPENMP
#include <omp.h>
#endif

namespace wetdem {
namespace {

struct Found {
  std::int32_t b;
  std::int8_t s[3];
};

}  // namespace

NeighbourStats build_pairs(Particles& p, bool periodic, const PeriodicCell& cell,
                           const NeighbourParams& np, PairTable& out) {
  const Index n = p.n;
  NeighbourStats stats;
  double rmax = 0;
  for (Index i = 0; i < n; ++i) rmax = std::max(rmax, p.radius[i]);
  const double extra = np.range + np.skin;
  const double max_cut = 2.0 * rmax + extra;

  // Fractional coordinates s in [0, 1)^3 and the perpendicular widths W of the domain.
  std::vector<double> s(static_cast<size_t>(3 * n));
  Vec3 widths;
  Mat3 h = Mat3::Identity();
  Vec3 origin = Vec3::Zero();
  if (periodic) {
    h = cell.h;
    const Mat3 hinv = cell.inverse();
    widths = cell.widths();
    for (int k = 0; k < 3; ++k) {
      if (!(widths[k] >= 2.0 * max_cut)) {  // (a non-finite cell too)
        char buf[320];
        std::snprintf(buf, sizeof buf,
                      "periodic cell too small: width %g m along cell vector %d is below twice "
                      "the largest interaction distance, 2 x %g m (largest diameter %g m + "
                      "interaction range %g m + skin %g m); use more particles or a larger cell",
                      widths[k], k, max_cut, 2.0 * rmax, np.range, np.skin);
        throw std::runtime_error(buf);
      }
    }
#pragma omp parallel for schedule(static) if (n > 4096)
    for (Index i = 0; i < n; ++i) {
      Vec3 si = hinv * load3(p.pos.data(), i);
      for (int k = 0; k < 3; ++k) {
        si[k] -= std::floor(si[k]);
        if (si[k] >= 1.0) si[k] = 0.0;  // guard -tiny -> 1.0 after floor
      }
      store3(p.pos.data(), i, h * si);
      store3(s.data(), i, si);
    }
  } else {
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (Index i = 0; i < n; ++i) {
      const Vec3 x = load3(p.pos.data(), i);
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
    }
    // a flat or empty extent gets the width of one interaction so bins stay meaningful
    widths = (hi - lo).cwiseMax(Vec3::Constant(max_cut)) * (1.0 + 1e-12);
    origin = lo;
    for (Index i = 0; i < n; ++i) {
      const Vec3 x = load3(p.pos.data(), i);
      for (int k = 0; k < 3; ++k) s[3 * i + k] = std::min((x[k] - lo[k]) / widths[k], 1.0 - 1e-16);
    }
  }

  // Bin size: about the reach of a typical (median) particle, never below the mean spacing.
  double rmed = 0.0;
  {
    std::vector<double> rs(p.radius.begin(), p.radius.end());
    std::nth_element(rs.begin(), rs.begin() + static_cast<long>(rs.size() / 2), rs.end());
    if (!rs.empty()) rmed = rs[rs.size() / 2];
  }
  const double vol = widths.prod();
  double w_target = std::max(2.0 * rmed + extra, std::cbrt(vol / std::max<Index>(n, 1)));
  int nb[3];
  for (;;) {
    Index tot = 1;
    for (int k = 0; k < 3; ++k) {
      nb[k] = static_cast<int>(std::max(1.0, std::floor(widths[k] / w_target)));
      tot *= nb[k];
    }
    if (tot <= 4 * n + 27) break;
    w_target *= 1.25;
  }
  const Index nbins = static_cast<Index>(nb[0]) * nb[1] * nb[2];
  stats.bins = nbins;

  // Counting sort of particles into bins. (bin_of then becomes each particle's slot in bin
  // order: the search reads its own coordinates there, so that a periodic cell's fractional
  // coordinates need not be kept twice: the peak memory of a rebuild.)
  std::vector<std::int32_t> bin_of(static_cast<size_t>(n));
  std::vector<std::int32_t> bin_start(static_cast<size_t>(nbins + 1), 0);  // (n < 2^31)
  std::vector<std::int32_t> bin_items(static_cast<size_t>(n));
  for (Index i = 0; i < n; ++i) {
    int c[3];
    for (int k = 0; k < 3; ++k) c[k] = std::min(nb[k] - 1, static_cast<int>(s[3 * i + k] * nb[k]));
    const Index bi = (static_cast<Index>(c[2]) * nb[1] + c[1]) * nb[0] + c[0];
    bin_of[i] = static_cast<std::int32_t>(bi);
    ++bin_start[bi + 1];
  }
  for (Index b = 0; b < nbins; ++b) bin_start[b + 1] += bin_start[b];
  {
    std::vector<std::int32_t> fill(bin_start.begin(), bin_start.end() - 1);
    for (Index i = 0; i < n; ++i) {
      const std::int32_t q = fill[bin_of[i]]++;
      bin_items[q] = static_cast<std::int32_t>(i);
      bin_of[i] = q;
    }
  }
  const std::vector<std::int32_t>& slot_of = bin_of;

  // The bins' contents in bin order: each slot's coordinates (fractional when periodic, else
  // the positions), radius and index, so that a row of bins along x is one contiguous run of
  // slots and the search reads them in sequence, not through the particle index.
  const size_t n1 = static_cast<size_t>(n);
  std::vector<double> slot_c(3 * n1), slot_r(n1);
  {
    const double* const src = periodic ? s.data() : p.pos.data();
    for (size_t q = 0; q < n1; ++q) {
      const size_t j = static_cast<size_t>(bin_items[q]);
      for (int k = 0; k < 3; ++k) slot_c[3 * q + k] = src[3 * j + k];
      slot_r[q] = p.radius[j];
    }
  }
  if (periodic) std::vector<double>().swap(s);  // (now in slot_c, in bin order)
  // A bin coordinate c in [-span, 2 span] (span = nb + 1, the clamps below) wrapped into
  // [0, nb): a table per axis, instead of two integer divisions per bin visited.
  std::vector<int> wrap[3];
  for (int k = 0; k < 3; ++k) {
    const int span = nb[k] + 1;
    wrap[k].resize(static_cast<size_t>(3 * span + 1));
    for (int c = -span; c <= 2 * span; ++c)
      wrap[k][static_cast<size_t>(c + span)] = ((c % nb[k]) + nb[k]) % nb[k];
  }
  auto wrapped = [&](int k, int c) { return wrap[k][static_cast<size_t>(c + nb[k] + 1)]; };

  // Search: each thread handles a contiguous range of particles; outputs are concatenated in
  // particle order, so the table does not depend on the thread count.
  int nthreads = 1;
#ifdef WETDEM_HAVE_OPENMP
  if (n > 4096) nthreads = omp_get_max_threads();
#endif
  std::vector<std::vector<Found>> found(static_cast<size_t>(nthreads));
  std::vector<std::vector<Index>> counts(static_cast<size_t>(nthreads));
  std::vector<Index> checked(static_cast<size_t>(nthreads), 0);
#pragma omp parallel num_threads(nthreads)
  {
    int tid = 0, nt = 1;
#ifdef WETDEM_HAVE_OPENMP
    tid = omp_get_thread_num();
    nt = omp_get_num_threads();
#endif
    const Index i0 = n * tid / nt, i1 = n * (tid + 1) / nt;
    auto& mine = found[static_cast<size_t>(tid)];
    auto& cnt = counts[static_cast<size_t>(tid)];
    cnt.assign(static_cast<size_t>(i1 - i0), 0);
    Index nchk = 0;
    const double* const sc = slot_c.data();
    const double* const sr = slot_r.data();
    const std::int32_t* const sid = bin_items.data();
    const std::int32_t* const start = bin_start.data();
    // The candidates of slots [q0, q1) for particle i: the same tests, in the same
    // arithmetic, as a search over the particles themselves.
    auto scan = [&](Index i, double ri, const Vec3& ci, Index q0, Index q1) WETDEM_INLINE {
      for (Index q = q0; q < q1; ++q) {
        const double rj = sr[q];
        const std::int32_t j = sid[q];
        // particle i looks for j when j is not larger (ties: higher index): each pair once
        if (!(rj < ri || (rj == ri && j > i))) continue;
        ++nchk;
        const double cut = ri + rj + extra;
        const Vec3 cj(sc[3 * q], sc[3 * q + 1], sc[3 * q + 2]);
        Vec3 dx;
        Found f{j, {0, 0, 0}};
        if (periodic) {
          Vec3 ds = cj - ci;
          for (int k = 0; k < 3; ++k) {
            // the nearest image: -round(ds) for ds in (-1, 1), a tie at +-0.5 to 0 (as
            // nearbyint rounds, half to even), by comparisons instead of a libm call
            const double sh = double(ds[k] < -0.5) - double(ds[k] > 0.5);
            ds[k] += sh;
            f.s[k] = static_cast<std::int8_t>(sh);
          }
          dx = h * ds;
        } else {
          dx = cj - ci;
        }
        if (dx.squaredNorm() < cut * cut) mine.push_back(f);
      }
    };
    for (Index i = i0; i < i1; ++i) {
      const size_t first = mine.size();
      const double ri = p.radius[i];
      const double reach = 2.0 * ri + extra;
      int lo[3], hi[3];
      // (its fractional coordinates: in its slot when periodic)
      const double* const si = periodic ? &sc[3 * static_cast<size_t>(slot_of[i])] : &s[3 * i];
      for (int k = 0; k < 3; ++k) {
        const double sk = si[k], d = reach / widths[k];
        // clamp in floating point first: a thin domain makes d huge
        const double span = static_cast<double>(nb[k]) + 1.0;
        lo[k] = static_cast<int>(std::max(-span, std::floor((sk - d) * nb[k])));
        hi[k] = static_cast<int>(std::min(2.0 * span, std::floor((sk + d) * nb[k])));
        if (periodic) {
          if (hi[k] - lo[k] + 1 >= nb[k]) {  // every bin of the axis, each once
            lo[k] = 0;
            hi[k] = nb[k] - 1;
          }
        } else {
          lo[k] = std::max(lo[k], 0);
          hi[k] = std::min(hi[k], nb[k] - 1);
        }
      }
      const Vec3 ci = periodic ? Vec3(si[0], si[1], si[2]) : load3(p.pos.data(), i);
      // Along x the bins lo..hi, wrapped, are one run of consecutive bins or two (split where
      // they cross the cell's face); either way a run of consecutive slots in each row.
      const int x0 = wrapped(0, lo[0]);
      const int x1 = wrapped(0, hi[0]);
      const bool split = x1 < x0;  // (never when the range is all bins, or walls clamp it)
      for (int cz = lo[2]; cz <= hi[2]; ++cz) {
        const Index bz = wrapped(2, cz);
        for (int cy = lo[1]; cy <= hi[1]; ++cy) {
          const Index by = wrapped(1, cy);
          const Index row = (bz * nb[1] + by) * nb[0];
          if (split) {
            scan(i, ri, ci, start[row + x0], start[row + nb[0]]);
            scan(i, ri, ci, start[row], start[row + x1 + 1]);
          } else {
            scan(i, ri, ci, start[row + x0], start[row + x1 + 1]);
          }
        }
      }
      std::sort(mine.begin() + static_cast<std::ptrdiff_t>(first), mine.end(),
                [](const Found& u, const Found& v) { return u.b < v.b; });
      cnt[static_cast<size_t>(i - i0)] = static_cast<Index>(mine.size() - first);
    }
    checked[static_cast<size_t>(tid)] = nchk;
  }
  (void)origin;

  Index total = 0;
  for (auto& f : found) total += static_cast<Index>(f.size());
  for (auto c : checked) stats.candidates_checked += c;
  out.resize_keys(total);  // the caller sizes the state and the outputs
  out.a_start.assign(static_cast<size_t>(n + 1), 0);
  {
    Index k = 0, i = 0;
    for (size_t t = 0; t < found.size(); ++t) {
      for (size_t q = 0; q < counts[t].size(); ++q, ++i) out.a_start[i + 1] = counts[t][q];
      for (const auto& f : found[t]) {
        out.b[k] = f.b;
        for (int d = 0; d < 3; ++d) out.shift[3 * k + d] = f.s[d];
        ++k;
      }
    }
    for (Index q = 0; q < n; ++q) out.a_start[q + 1] += out.a_start[q];
    for (Index q = 0; q < n; ++q)
      for (Index e = out.a_start[q]; e < out.a_start[q + 1]; ++e)
        out.a[e] = static_cast<std::int32_t>(q);
  }
  // Transposed index: pairs by b, in increasing pair order.
  out.b_start.assign(static_cast<size_t>(n + 1), 0);
  for (Index e = 0; e < total; ++e) ++out.b_start[out.b[e] + 1];
  for (Index q = 0; q < n; ++q) out.b_start[q + 1] += out.b_start[q];
  out.b_list.resize(static_cast<size_t>(total));
  {
    std::vector<Index> fill(out.b_start.begin(), out.b_start.end() - 1);
    for (Index e = 0; e < total; ++e) out.b_list[fill[out.b[e]]++] = static_cast<std::int32_t>(e);
  }
  return stats;
}

void build_wall_candidates(const Particles& p, const WallBox& box, const NeighbourParams& np,
                           WallTable& out) {
  const Index n = p.n;
  out.particle.clear();
  out.wall.clear();
  out.start.assign(static_cast<size_t>(n + 1), 0);
  for (Index i = 0; i < n; ++i) {
    const Vec3 x = load3(p.pos.data(), i);
    const double cut = p.radius[i] + np.wall_range + np.skin;
    for (int k = 0; k < 3; ++k) {
      if (x[k] - box.lo[k] < cut) {
        out.particle.push_back(static_cast<std::int32_t>(i));
        out.wall.push_back(static_cast<std::int8_t>(2 * k));
      }
      if (box.hi[k] - x[k] < cut) {
        out.particle.push_back(static_cast<std::int32_t>(i));
        out.wall.push_back(static_cast<std::int8_t>(2 * k + 1));
      }
    }
    out.start[i + 1] = static_cast<Index>(out.particle.size());
  }
  out.fn.assign(out.particle.size(), 0.0);
}

std::vector<Index> carry_history(const PairTable& old, PairTable& fresh) {
  std::vector<Index> orphans;
  const Index no = old.size(), nf = fresh.size();
  Index u = 0;
  auto lost = [&](Index q) {
    if (old.flags[q] & kBridge) orphans.push_back(q);
  };
  for (Index v = 0; v < nf && u < no; ++v) {
    const auto ka = fresh.a[v], kb = fresh.b[v];
    while (u < no && (old.a[u] < ka || (old.a[u] == ka && old.b[u] < kb))) lost(u++);
    if (u < no && old.a[u] == ka && old.b[u] == kb) {
      for (int d = 0; d < 3; ++d) fresh.shear[3 * v + d] = old.shear[3 * u + d];
      fresh.flags[v] = old.flags[u];
      fresh.fn[v] = old.fn[u];
      if (fresh.wet && old.wet) {
        fresh.volume[v] = old.volume[u];
        fresh.cap_force[v] = old.cap_force[u];
        fresh.filling[2 * v] = old.filling[2 * u];
        fresh.filling[2 * v + 1] = old.filling[2 * u + 1];
      }
      ++u;
    }
  }
  while (u < no) lost(u++);
  return orphans;
}

}  // namespace wetdem
