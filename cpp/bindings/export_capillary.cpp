// pybind11 bindings of the capillary bridge laws: wetdem._core.capillary.
// Vectorised loops over flat float64 arrays with the GIL released; validation lives in
// wetdem/capillary.py (the core trusts its inputs).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <string>
#include <vector>

#include "exports.hpp"
#include "wetdem/capillary/young_laplace.hpp"

namespace py = pybind11;
using namespace wetdem::capillary;

namespace wetdem::bindings {
namespace {

using Arr = py::array_t<double, py::array::c_style | py::array::forcecast>;

const char* const kKeys[] = {"force",        "volume",       "filling_angle1", "filling_angle2",
                             "neck_radius",  "wetted_area1", "wetted_area2",   "liquid_gas_area",
                             "lg_nn11",      "lg_nn33",      "rupture_distance"};
constexpr int kNOut = 11;

// Runs make(i).eval(r1[i], r2[i], gap[i], control[i]) for every i (OpenMP, GIL released).
template <class Make>
py::dict run(Arr r1, Arr r2, Arr gap, Arr control, Make make, bool dynamic) {
  const py::ssize_t n = r1.size();
  if (r2.size() != n || gap.size() != n || control.size() != n)
    throw std::invalid_argument("arrays must have the same size");
  std::vector<py::array_t<double>> out;
  std::vector<double*> p;
  for (int k = 0; k < kNOut; ++k) {
    out.emplace_back(n);
    p.push_back(out.back().mutable_data());
  }
  py::array_t<bool> exists(n);
  bool* pe = exists.mutable_data();
  const double *a = r1.data(), *b = r2.data(), *g = gap.data(), *c = control.data();
  {
    py::gil_scoped_release release;
    auto body = [&](std::int64_t i) {
      const Bridge br = make(i).eval(a[i], b[i], g[i], c[i]);
      p[0][i] = br.force;
      p[1][i] = br.volume;
      p[2][i] = br.filling1;
      p[3][i] = br.filling2;
      p[4][i] = br.neck;
      p[5][i] = br.wetted1;
      p[6][i] = br.wetted2;
      p[7][i] = br.area_lg;
      p[8][i] = br.nn11;
      p[9][i] = br.nn33;
      p[10][i] = br.rupture;
      pe[i] = br.exists;
    };
    if (dynamic) {
#pragma omp parallel for schedule(dynamic, 1)
      for (std::int64_t i = 0; i < n; ++i) body(i);
    } else {
#pragma omp parallel for schedule(static)
      for (std::int64_t i = 0; i < n; ++i) body(i);
    }
  }
  py::dict d;
  for (int k = 0; k < kNOut; ++k) d[kKeys[k]] = out[k];
  d["exists"] = exists;
  return d;
}

py::dict profile_dict(const YLProfile& p) {
  py::dict d;
  d["valid"] = p.valid;
  d["gap"] = p.gap;
  d["volume"] = p.volume;
  d["force"] = p.force;
  d["delta1"] = p.delta1;
  d["delta2"] = p.delta2;
  d["neck"] = p.neck;
  d["area_lg"] = p.area_lg;
  d["nn11"] = p.nn11;
  d["nn33"] = p.nn33;
  d["omega"] = p.omega;
  return d;
}

}  // namespace

void export_capillary(py::module_& m) {
  m.def(
      "young_laplace",
      [](Arr r1, Arr r2, Arr gap, Arr s, Arr gamma, Arr theta) {
        const double *pg = gamma.data(), *pt = theta.data();
        return run(
            r1, r2, gap, s, [=](std::int64_t i) { return YoungLaplace{pg[i], pt[i]}; }, true);
      },
      "Exact Young-Laplace law on flat arrays (r1, r2, gap, suction, gamma, theta).");
  m.def(
      "yl_profile",
      [](double u, double a, double b, double theta, double delta1) {
        return profile_dict(yl_profile(u, a, b, theta, delta1));
      },
      "Dimensionless constant-suction profile for filling angle delta1 on sphere a.");
  m.def(
      "yl_family",
      [](double u, double a, double b, double theta, double gap) {
        YLFamily fam;
        yl_family(u, a, b, theta, fam);
        py::dict d;
        d["ok"] = fam.ok;
        d["rupture"] = fam.rupture;
        d["fold_delta"] = fam.fold_delta;
        d["stable_delta"] = yl_stable_delta(fam, gap);
        d["unstable_delta"] = yl_unstable_delta(fam, gap);
        return d;
      },
      "Fold (rupture) of the family and the stable/unstable filling angles at a gap.");
}

}  // namespace wetdem::bindings
