// pybind11 bindings of wetdem::Scene. Arrays of the state are exported as read-only,
// zero-copy views whose lifetime is tied to the Python Scene object.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cstring>
#include <stdexcept>
#include <type_traits>

#include "exports.hpp"
#include "wetdem/capillary/table.hpp"
#include "wetdem/scene.hpp"

namespace py = pybind11;
using wetdem::Index;
using wetdem::Mat3;
using wetdem::Scene;
using wetdem::Vec3;

namespace wetdem::bindings {
namespace {

py::array view(Scene& s, py::handle owner, std::vector<double>& v, Index cols) {
  std::vector<py::ssize_t> shape, strides;
  const Index rows = s.p.n;
  if (cols == 1) {
    shape = {rows};
    strides = {static_cast<py::ssize_t>(sizeof(double))};
  } else {
    shape = {rows, cols};
    strides = {static_cast<py::ssize_t>(cols * sizeof(double)),
               static_cast<py::ssize_t>(sizeof(double))};
  }
  py::array a(py::dtype::of<double>(), shape, strides, v.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

void copy_in(std::vector<double>& dst, const py::array_t<double, py::array::c_style>& src,
             size_t count, const char* name) {
  if (static_cast<size_t>(src.size()) != count)
    throw std::invalid_argument(std::string(name) + ": wrong number of values");
  std::memcpy(dst.data(), src.data(), count * sizeof(double));
}

py::dict interactions(Scene& s) {
  s.settle_bridge_shapes();  // (filling angles, and volumes under suction, evaluated now)
  const Index np = s.pairs.size();
  py::array_t<std::int32_t> a(np), b(np);
  py::array_t<std::int8_t> shift({np, Index(3)});
  py::array_t<double> fn(np), force({np, Index(3)}), shear({np, Index(3)}), branch({np, Index(3)}),
      normal({np, Index(3)}), gap(np);
  py::array_t<bool> contact(np), bridge(np);
  py::array_t<double> fcap(np), vol(np), fill({np, Index(2)});
  auto BR = bridge.mutable_unchecked<1>();
  auto FC = fcap.mutable_unchecked<1>();
  auto VO = vol.mutable_unchecked<1>();
  auto FI = fill.mutable_unchecked<2>();
  const bool wet = !s.pairs.cap_force.empty();
  auto A = a.mutable_unchecked<1>();
  auto B = b.mutable_unchecked<1>();
  auto S = shift.mutable_unchecked<2>();
  auto FN = fn.mutable_unchecked<1>();
  auto F = force.mutable_unchecked<2>();
  auto T = shear.mutable_unchecked<2>();
  auto L = branch.mutable_unchecked<2>();
  auto N = normal.mutable_unchecked<2>();
  auto G = gap.mutable_unchecked<1>();
  auto C = contact.mutable_unchecked<1>();
  for (Index k = 0; k < np; ++k) {
    const Index i = s.pairs.a[k], j = s.pairs.b[k];
    A(k) = s.pairs.a[k];
    B(k) = s.pairs.b[k];
    const Vec3 d = s.branch(k);
    const double dist = d.norm();
    for (int c = 0; c < 3; ++c) {
      S(k, c) = s.pairs.shift[3 * k + c];
      F(k, c) = s.pairs.out[k].force[c];
      T(k, c) = s.pairs.shear[3 * k + c];
      L(k, c) = d[c];
      N(k, c) = dist > 0 ? d[c] / dist : 0.0;
    }
    FN(k) = s.pairs.fn[k];
    G(k) = dist - s.p.radius[i] - s.p.radius[j];
    C(k) = (s.pairs.flags[k] & wetdem::kInContact) != 0;
    BR(k) = (s.pairs.flags[k] & wetdem::kBridge) != 0;
    FC(k) = wet ? s.pairs.cap_force[k] : 0.0;
    VO(k) = wet ? s.pairs.volume[k] : 0.0;
    FI(k, 0) = wet ? s.pairs.filling[2 * k] : 0.0;
    FI(k, 1) = wet ? s.pairs.filling[2 * k + 1] : 0.0;
  }
  py::dict out;
  out["i"] = a;
  out["j"] = b;
  out["image"] = shift;
  out["normal_force"] = fn;
  out["force"] = force;
  out["tangential_force"] = shear;
  out["branch"] = branch;
  out["normal"] = normal;
  out["gap"] = gap;
  out["in_contact"] = contact;
  out["bridge"] = bridge;
  out["capillary_force"] = fcap;
  out["bridge_volume"] = vol;
  out["filling_angle"] = fill;
  return out;
}

py::dict energies(const Scene& s) {
  const auto e = s.energies();
  py::dict d;
  d["kinetic_translational"] = e.kinetic_translational;
  d["kinetic_rotational"] = e.kinetic_rotational;
  d["elastic_normal"] = e.elastic_normal;
  d["elastic_tangential"] = e.elastic_tangential;
  d["friction"] = e.friction;
  d["viscous"] = e.viscous;
  d["local_damping"] = e.local_damping;
  d["boundary_work"] = e.boundary_work;
  return d;
}

}  // namespace

void export_scene(py::module_& m) {
  // the largest boundary strain per step a run accepts (Scene::kMaxStepStrain)
  m.attr("MAX_STEP_STRAIN") = Scene::kMaxStepStrain;
  py::class_<Scene>(m, "Scene")
      .def(py::init<>())
      .def("set_particles",
           [](Scene& s, py::array_t<double, py::array::c_style> pos,
              py::array_t<double, py::array::c_style> radii, double density) {
             const Index n = static_cast<Index>(radii.size());
             s.p.resize(n);
             copy_in(s.p.pos, pos, static_cast<size_t>(3 * n), "positions");
             copy_in(s.p.radius, radii, static_cast<size_t>(n), "radii");
             s.p.set_density(density);
             s.invalidate();
           })
      .def("set_periodic",
           [](Scene& s, const Mat3& h) {
             s.periodic = true;
             s.cell.h = h;
             s.invalidate();
           })
      .def("set_walls",
           [](Scene& s, const Vec3& lo, const Vec3& hi) {
             s.periodic = false;
             s.walls.lo = lo;
             s.walls.hi = hi;
             s.invalidate();
           })
      .def("set_linear",
           [](Scene& s, double young, double ratio, double tan_phi, double beta) {
             s.model = wetdem::ContactModel::kLinear;
             s.linear = {young, ratio, tan_phi, beta};
             s.invalidate();
           })
      .def("set_hertz_mindlin",
           [](Scene& s, double e_star, double g_star, double tan_phi, double beta) {
             s.model = wetdem::ContactModel::kHertzMindlin;
             s.hertz = {e_star, g_star, tan_phi, beta};
             s.invalidate();
           })
      .def("set_state",
           [](Scene& s, const std::string& what, py::array_t<double, py::array::c_style> v) {
             std::vector<double>* dst = nullptr;
             if (what == "positions") dst = &s.p.pos;
             if (what == "velocities") dst = &s.p.vel;
             if (what == "angular_velocities") dst = &s.p.omega;
             if (!dst) throw std::invalid_argument("unknown state array " + what);
             copy_in(*dst, v, static_cast<size_t>(3 * s.p.n), what.c_str());
             s.invalidate();
           })
      .def("set_strain_rate",
           [](Scene& s, int axis, double rate) {
             auto& a = s.control.axis.at(static_cast<size_t>(axis));
             a.mode = wetdem::AxisControl::kStrainRate;
             a.strain_rate = rate;
             // effective from the next step, not one step later through apply_control()
             if (s.periodic) {
               s.cell.L(axis, axis) = -rate;
             } else {
               const double w = s.walls.hi[axis] - s.walls.lo[axis];
               s.walls.vlo[axis] = 0.5 * rate * w;
               s.walls.vhi[axis] = -0.5 * rate * w;
             }
           })
      .def(
          "set_stress_target",
          [](Scene& s, int axis, double stress, double gain, double max_rate, double scale,
             double integral_time) {
            auto& a = s.control.axis.at(static_cast<size_t>(axis));
            // the integral carries over when the same target is set again (a resumed path)
            const bool same = a.mode == wetdem::AxisControl::kStress && a.stress == stress &&
                              a.integral_time == integral_time;
            if (!same) a.integral = 0.0;
            a.mode = wetdem::AxisControl::kStress;
            a.stress = stress;
            a.gain = gain;
            a.max_rate = max_rate;
            a.stress_scale = scale;
            a.integral_time = integral_time;
          },
          py::arg("axis"), py::arg("stress"), py::arg("gain"), py::arg("max_rate"),
          py::arg("scale"), py::arg("integral_time") = 0.0)
      .def("set_velocity_gradient", [](Scene& s, const Mat3& L) { s.cell.L = L; })
      .def(
          "set_capillary",
          [](Scene& s, const std::string& law, double gamma, double theta, bool drying,
             const wetdem::capillary::YLTableData* table, double f0, double delta_max,
             double richefeu_c) {
            using wetdem::CapillaryModel;
            auto& w = s.wet;
            w.drying = drying;
            w.set_parameters(gamma, theta, table, f0, delta_max, richefeu_c);
            const std::pair<const char*, CapillaryModel> names[] = {
                {"none", CapillaryModel::kNone},
                {"young_laplace", CapillaryModel::kYoungLaplace},
                {"young_laplace_table", CapillaryModel::kYoungLaplaceTable},
                {"toroidal", CapillaryModel::kToroidal},
                {"willett", CapillaryModel::kWillett},
                {"willett_simple", CapillaryModel::kWillettSimple},
                {"rabinovich", CapillaryModel::kRabinovich},
                {"soulie", CapillaryModel::kSoulie},
                {"richefeu", CapillaryModel::kRichefeu},
                {"constant", CapillaryModel::kConstant}};
            bool found = false;
            for (const auto& [name, model] : names)
              if (law == name) w.model = model, found = true;
            if (!found) throw std::invalid_argument("unknown capillary law " + law);
            if (w.model == CapillaryModel::kYoungLaplaceTable && !table)
              throw std::invalid_argument("young_laplace_table needs its table");
            w.reservoir.assign(static_cast<size_t>(s.p.n), 0.0);
            // keep the contact history; give the table (empty) bridge arrays
            auto& t = s.pairs;
            const size_t np = static_cast<size_t>(t.size());
            t.wet = w.active();
            t.cap_force.assign(t.wet ? np : 0, 0.0);
            t.volume.assign(t.wet ? np : 0, 0.0);
            t.filling.assign(t.wet ? 2 * np : 0, 0.0);
            for (auto& f : t.flags) f &= static_cast<std::uint8_t>(~wetdem::kBridge);
            s.invalidate();
          },
          py::arg("law"), py::arg("gamma"), py::arg("theta"), py::arg("drying"),
          py::arg("table").none(true), py::arg("f0") = 0.0, py::arg("delta_max") = 0.0,
          py::arg("richefeu_c") = 0.9)
      .def_property(
          "suction", [](const Scene& s) { return s.wet.suction; },
          [](Scene& s, double v) {
            s.wet.suction = v;
            s.update_range();
            s.invalidate();  // run(0) re-evaluates the bridges at the new suction
          })
      .def_property(
          "drying", [](const Scene& s) { return s.wet.drying; },
          [](Scene& s, bool v) { s.wet.drying = v; })
      .def_property(
          "min_bridge_volume", [](const Scene& s) { return s.wet.min_bridge_volume; },
          [](Scene& s, double v) { s.wet.min_bridge_volume = v; })
      .def("bridge_reach", &Scene::bridge_reach)
      .def("reservoir",
           [](const Scene& s) {
             py::array_t<double> a(static_cast<py::ssize_t>(s.wet.reservoir.size()));
             std::memcpy(a.mutable_data(), s.wet.reservoir.data(),
                         s.wet.reservoir.size() * sizeof(double));
             return a;
           })
      .def("set_reservoir",
           [](Scene& s, py::array_t<double, py::array::c_style> v) {
             s.wet.reservoir.resize(static_cast<size_t>(s.p.n));
             copy_in(s.wet.reservoir, v, static_cast<size_t>(s.p.n), "reservoir");
             s.update_range();
           })
      .def("wet_contacts",
           [](Scene& s, double volume_per_bridge) {
             // a bridge of the given volume on every pair now in contact (volume control)
             Index made = 0;
             for (Index k = 0; k < s.pairs.size(); ++k) {
               const Index a = s.pairs.a[k], b = s.pairs.b[k];
               const Vec3 d = s.branch(k);
               if (d.norm() < s.p.radius[a] + s.p.radius[b]) {
                 s.pairs.flags[k] |= wetdem::kBridge;
                 s.pairs.volume[k] = volume_per_bridge;
                 ++made;
               }
             }
             s.update_range();
             s.invalidate();
             return made;
           })
      .def_readwrite("dt", &Scene::dt)
      .def_readwrite("local_damping", &Scene::local_damping)
      .def_readwrite("gravity", &Scene::gravity)
      .def_readwrite("rotations", &Scene::rotations)
      .def_readwrite("track_energy", &Scene::track_energy)
      .def_readwrite("check_stability", &Scene::check_stability)
      .def_readwrite("max_step_strain", &Scene::max_step_strain)
      .def_readwrite("timing", &Scene::timing)
      .def_readwrite("lane_kicks", &Scene::lane_kicks,
                     "The particle pass's lane path in the middle of a run (the same bits as "
                     "the per-particle path, which False forces)")
      .def_readonly("lane_steps", &Scene::lane_steps,
                    "Particle passes that took the lane path (diagnostics)")
      .def_property(
          "skin", [](const Scene& s) { return s.nparams.skin; },
          [](Scene& s, double v) { s.nparams.skin = v; })
      .def_property(
          "range", [](const Scene& s) { return s.nparams.range; },
          [](Scene& s, double v) {
            s.user_range = v;
            s.update_range();
          })
      .def_readonly("periodic", &Scene::periodic)
      .def_readonly("step_count", &Scene::step_count)
      .def_readonly("time", &Scene::time)
      .def_readonly("rebuilds", &Scene::rebuilds)
      .def_readwrite("servo_viscous_cap", &Scene::servo_viscous_cap)
      .def_readonly("servo_capped_steps", &Scene::servo_capped_steps)
      .def_property_readonly("viscous_modulus", &Scene::viscous_modulus)
      .def_readonly("error", &Scene::error)
      .def_readonly("error_step", &Scene::error_step)
      .def_property_readonly("n", [](const Scene& s) { return s.p.n; })
      .def_property_readonly("cell_matrix", [](const Scene& s) { return s.cell.h; })
      .def_property_readonly("velocity_gradient", [](const Scene& s) { return s.cell.L; })
      .def_property_readonly("walls_lo", [](const Scene& s) { return s.walls.lo; })
      .def_property_readonly("walls_hi", [](const Scene& s) { return s.walls.hi; })
      .def_property_readonly("wall_forces", [](const Scene& s) { return s.walls.force; })
      .def_property_readonly(
          "wall_velocities",
          [](const Scene& s) { return py::make_tuple(s.walls.vlo, s.walls.vhi); })
      .def_property_readonly("step_bytes", &Scene::step_bytes,
                             "Bytes of the arrays a step reads or writes (cache.hpp)")
      .def_property_readonly("streamed_records", &Scene::streamed_records,
                             "Whether the last force evaluation streamed its pair records")
      .def_property_readonly("timers",
                             [](const Scene& s) {
                               return py::make_tuple(s.timers.neighbours, s.timers.forces,
                                                     s.timers.integration);
                             })
      .def_property_readonly("n_pairs", [](const Scene& s) { return s.pairs.size(); })
      .def_property_readonly("neighbour_stats",
                             [](const Scene& s) {
                               py::dict d;
                               d["bins"] = s.last_stats.bins;
                               d["candidates_checked"] = s.last_stats.candidates_checked;
                               d["pairs"] = s.pairs.size();
                               d["rebuilds"] = s.rebuilds;
                               return d;
                             })
      .def("run", &Scene::run, py::arg("steps"), py::call_guard<py::gil_scoped_release>())
      .def("rebuild", &Scene::rebuild, py::call_guard<py::gil_scoped_release>())
      .def("love_stress", &Scene::love_stress, py::arg("part") = 0)
      .def("boundary_stress", &Scene::boundary_stress)
      .def("wall_stress", &Scene::wall_stress)
      .def("volume", &Scene::volume)
      .def("critical_timestep", &Scene::critical_timestep)
      .def("contact_springs",
           [](const Scene& s) {
             const Scene::Springs sp = s.contact_springs();
             auto vec = [](const auto& v) {
               using T = typename std::decay_t<decltype(v)>::value_type;
               py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
               if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(T));
               return a;
             };
             py::dict d;
             d["kn"] = vec(sp.kn);
             d["kt"] = vec(sp.kt);
             d["arm_i"] = vec(sp.arm_a);
             d["arm_j"] = vec(sp.arm_b);
             d["wall_particle"] = vec(sp.wall_particle);
             d["wall"] = vec(sp.wall);
             d["wall_kn"] = vec(sp.wall_kn);
             d["dt_damped"] = sp.dt_damped;
             return d;
           })
      .def("first_coincident", &Scene::first_coincident, py::arg("fraction"))
      .def("unbalanced_force_ratio", &Scene::unbalanced_force_ratio)
      .def("resultant_forces",
           [](const Scene& s) {
             auto v = s.resultant_forces();
             py::array_t<double> a({s.p.n, Index(3)});
             std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(double));
             return a;
           })
      .def("energies", &energies)
      .def("interactions", &interactions)
      .def("view", [](py::object self, const std::string& what) {
        Scene& s = self.cast<Scene&>();
        if (what == "positions") return view(s, self, s.p.pos, 3);
        if (what == "velocities") return view(s, self, s.p.vel, 3);
        if (what == "angular_velocities") return view(s, self, s.p.omega, 3);
        if (what == "forces") return view(s, self, s.p.force, 3);
        if (what == "torques") return view(s, self, s.p.torque, 3);
        if (what == "radii") return view(s, self, s.p.radius, 1);
        if (what == "masses") return view(s, self, s.p.mass, 1);
        throw std::invalid_argument("unknown state array " + what);
      });
}

}  // namespace wetdem::bindings
