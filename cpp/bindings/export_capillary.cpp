// pybind11 bindings of the capillary bridge laws: wetdem._core.capillary.
// Vectorised loops over flat float64 arrays with the GIL released; validation lives in
// wetdem/capillary.py (the core trusts its inputs).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "exports.hpp"
#include "wetdem/capillary/closed_form.hpp"
#include "wetdem/capillary/table.hpp"
#include "wetdem/capillary/toroidal.hpp"
#include "wetdem/capillary/young_laplace.hpp"
#include "wetdem/fminmax.hpp"

namespace py = pybind11;
using namespace wetdem::capillary;

namespace wetdem::bindings {
namespace {

using Arr = py::array_t<double, py::array::c_style | py::array::forcecast>;

const char* const kKeys[] = {"force",       "volume",       "filling_angle1",  "filling_angle2",
                             "neck_radius", "wetted_area1", "wetted_area2",    "liquid_gas_area",
                             "lg_nn11",     "lg_nn33",      "rupture_distance"};
constexpr int kNOut = 11;
// fewest points of a closed-form law worth a parallel region (see run)
constexpr std::int64_t kMinParallelPoints = 4096;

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
    // A parallel region only where it pays: a closed form costs 10-100 ns a point, far less
    // than waking the other threads (microseconds alone, a scheduler slice on a loaded
    // machine: a one-point call took 24 ms with two other busy processes on 2 cores); an
    // exact solve costs 10-1000 us a point, so two points already pay.
    if (dynamic) {
#ifdef WETDEM_HAVE_OPENMP
#pragma omp parallel for schedule(dynamic, 1) if (n >= 2)
#endif
      for (std::int64_t i = 0; i < n; ++i) body(i);
    } else {
#ifdef WETDEM_HAVE_OPENMP
#pragma omp parallel for schedule(static) if (n >= kMinParallelPoints)
#endif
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

// Single-thread evaluator cost (what an inlined DEM loop pays): reps passes over the arrays,
// keeping only the force; returns (median ns per evaluation over passes, checksum).
template <class Make>
py::tuple kernel_cost(Arr r1, Arr r2, Arr gap, Arr control, Make make, int reps) {
  const py::ssize_t n = r1.size();
  const double *a = r1.data(), *b = r2.data(), *g = gap.data(), *c = control.data();
  std::vector<double> ns;
  double sum = 0.0;
  {
    py::gil_scoped_release release;
    for (int r = 0; r < reps; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      for (py::ssize_t i = 0; i < n; ++i) sum += make(i).eval(a[i], b[i], g[i], c[i]).force;
      const auto t1 = std::chrono::steady_clock::now();
      ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / double(n));
    }
  }
  std::sort(ns.begin(), ns.end());
  return py::make_tuple(ns[ns.size() / 2], sum);
}

// Binds a law whose parameters are (gamma, theta) per element.
template <class Law>
void def_gt(py::module_& m, const char* name, bool dynamic, const char* doc) {
  m.def(
      name,
      [dynamic](Arr r1, Arr r2, Arr gap, Arr control, Arr gamma, Arr theta) {
        const double *pg = gamma.data(), *pt = theta.data();
        return run(
            r1, r2, gap, control, [=](std::int64_t i) { return Law{pg[i], pt[i]}; }, dynamic);
      },
      doc);
}

}  // namespace

void export_capillary(py::module_& m) {
  m.def(
      "kernel_cost",
      [](const std::string& law, Arr r1, Arr r2, Arr gap, Arr control, double gamma, double theta,
         int reps, const YLTableData* table) -> py::tuple {
        auto k = [&](auto make) { return kernel_cost(r1, r2, gap, control, make, reps); };
        if (law == "young_laplace")
          return k([=](std::int64_t) { return YoungLaplace{gamma, theta}; });
        if (law == "young_laplace_table")
          return k([=](std::int64_t) { return YoungLaplaceTable{gamma, table}; });
        if (law == "toroidal") return k([=](std::int64_t) { return Toroidal{gamma, theta}; });
        if (law == "willett") return k([=](std::int64_t) { return Willett{gamma, theta}; });
        if (law == "willett_simple")
          return k([=](std::int64_t) { return WillettSimple{gamma, theta}; });
        if (law == "rabinovich") return k([=](std::int64_t) { return Rabinovich{gamma, theta}; });
        if (law == "soulie") return k([=](std::int64_t) { return Soulie{gamma, theta}; });
        if (law == "richefeu") return k([=](std::int64_t) { return Richefeu{gamma, theta, 0.9}; });
        if (law == "constant") return k([=](std::int64_t) { return ConstantForce{1e-5, 1e-5}; });
        throw std::invalid_argument("unknown law " + law);
      },
      py::arg("law"), py::arg("r1"), py::arg("r2"), py::arg("gap"), py::arg("control"),
      py::arg("gamma"), py::arg("theta"), py::arg("reps") = 5, py::arg("table") = nullptr,
      "Benchmark helper: median single-thread ns per eval() of a law (force only kept).");
  def_gt<Toroidal>(m, "toroidal", true,
                   "Toroidal law on flat arrays (r1, r2, gap, s, gamma, theta).");
  def_gt<Willett>(m, "willett", false, "Willett full fit (r1, r2, gap, V, gamma, theta).");
  def_gt<WillettSimple>(m, "willett_simple", false,
                        "Willett simple form (r1, r2, gap, V, gamma, theta).");
  def_gt<Rabinovich>(m, "rabinovich", false, "Rabinovich 2005 (r1, r2, gap, V, gamma, theta).");
  def_gt<Soulie>(m, "soulie", false, "Soulie 2006 (r1, r2, gap, V, gamma, theta).");
  m.def(
      "richefeu",
      [](Arr r1, Arr r2, Arr gap, Arr v, Arr gamma, Arr theta, double c) {
        const double *pg = gamma.data(), *pt = theta.data();
        return run(
            r1, r2, gap, v, [=](std::int64_t i) { return Richefeu{pg[i], pt[i], c}; }, false);
      },
      "Richefeu 2008 exponential law (r1, r2, gap, V, gamma, theta, c).");
  m.def(
      "constant",
      [](Arr r1, Arr r2, Arr gap, Arr v, double f0, double dmax) {
        return run(r1, r2, gap, v, [=](std::int64_t) { return ConstantForce{f0, dmax}; }, false);
      },
      "Constant force f0 within delta_max (r1, r2, gap, V, f0, delta_max).");
  py::class_<YLTableData>(m, "YLTable", "Dimensionless exact-solution table for one contact angle.")
      .def(
          py::init([](double theta, int nu, int nr, int ne, double umin, double umax, double rmax) {
            py::gil_scoped_release release;
            return new YLTableData(theta, nu, nr, ne, umin, umax, rmax);
          }),
          py::arg("theta"), py::arg("nu"), py::arg("nr"), py::arg("ne"), py::arg("u_min"),
          py::arg("u_max"), py::arg("r_max"))
      .def(py::init([](double theta, int nu, int nr, int ne, double umin, double umax, double rmax,
                       Arr values, Arr log_rupture) {
             std::vector<double> v(values.data(), values.data() + values.size());
             std::vector<double> r(log_rupture.data(), log_rupture.data() + log_rupture.size());
             return new YLTableData(theta, nu, nr, ne, umin, umax, rmax, std::move(v),
                                    std::move(r));
           }),
           py::arg("theta"), py::arg("nu"), py::arg("nr"), py::arg("ne"), py::arg("u_min"),
           py::arg("u_max"), py::arg("r_max"), py::arg("values"), py::arg("log_rupture"))
      .def_property_readonly("theta", &YLTableData::theta)
      .def_property_readonly("shape",
                             [](const YLTableData& t) {
                               return py::make_tuple(t.nu(), t.nr(), t.ne(), int(YLTableData::kQ));
                             })
      .def_property_readonly(
          "domain",
          [](const YLTableData& t) { return py::make_tuple(t.u_min(), t.u_max(), t.r_max()); })
      .def_property_readonly("failures", &YLTableData::failures)
      .def_property_readonly("values",
                             [](const YLTableData& t) {
                               return py::array_t<double>(t.values().size(), t.values().data());
                             })
      .def_property_readonly("log_rupture",
                             [](const YLTableData& t) {
                               return py::array_t<double>(t.log_rupture().size(),
                                                          t.log_rupture().data());
                             })
      .def(
          "evaluate",
          [](const YLTableData& t, Arr r1, Arr r2, Arr gap, Arr s, Arr gamma) {
            const double* pg = gamma.data();
            const YLTableData* tp = &t;
            return run(
                r1, r2, gap, s, [=](std::int64_t i) { return YoungLaplaceTable{pg[i], tp}; },
                false);
          },
          "Interpolated law on flat arrays (r1, r2, gap, suction, gamma).");
  m.def(
      "torus_profile",
      [](double u, double a, double b, double theta, double d1) {
        const TorusProfile p = torus_profile(u, a, b, theta, d1);
        py::dict d;
        d["valid"] = p.valid;
        d["gap"] = p.gap;
        d["volume"] = p.volume;
        d["force"] = p.force;
        d["delta1"] = p.delta1;
        d["delta2"] = p.delta2;
        d["neck"] = p.neck;
        d["r_ext"] = p.r_ext;
        d["r_int"] = p.r_int;
        d["area_lg"] = p.area_lg;
        d["nn11"] = p.nn11;
        d["nn33"] = p.nn33;
        return d;
      },
      "Dimensionless toroid for filling angle d1 on sphere a (lengths / L, u = s L / gamma).");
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
  m.def(
      "fminmax",
      [](double x, double y) {
        // the C library's own functions, called through pointers: GCC swaps the arguments of
        // a std::fmax call where it likes (C leaves the sign of fmax(-0, +0) open)
        double (*volatile c_fmax)(double, double) = &::fmax;
        double (*volatile c_fmin)(double, double) = &::fmin;
        return py::make_tuple(fmax_num(x, y), c_fmax(x, y), fmin_num(x, y), c_fmin(x, y));
      },
      "The laws' inline fmax and fmin of (x, y) beside the C library's: (fmax_num, fmax, "
      "fmin_num, fmin), for the test that they agree bit for bit.");
}

}  // namespace wetdem::bindings
