// Exact checkpoint of a Scene: every field that influences the next step, as NumPy arrays, so
// that a loaded scene continues bit-identically with the uninterrupted run.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cstring>
#include <stdexcept>
#include <string>

#include "exports.hpp"
#include "wetdem/capillary/table.hpp"
#include "wetdem/scene.hpp"

namespace py = pybind11;

namespace wetdem {

struct SceneCheckpoint {
  template <class T>
  static py::array_t<T> arr(const std::vector<T>& v) {
    py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
    if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(T));
    return a;
  }
  template <class T>
  static void get(const py::dict& d, const char* key, std::vector<T>& v) {
    auto a = d[key].cast<py::array_t<T, py::array::c_style | py::array::forcecast>>();
    v.assign(a.data(), a.data() + a.size());
  }
  static py::array_t<double> mat(const Mat3& m) {
    std::vector<double> v(9);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) v[3 * r + c] = m(r, c);
    return arr(v);
  }
  static Mat3 mat_of(const py::dict& d, const char* key) {
    std::vector<double> v;
    get(d, key, v);
    if (v.size() != 9) throw std::invalid_argument(std::string("checkpoint: bad ") + key);
    Mat3 m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m(r, c) = v[3 * r + c];
    return m;
  }
  static py::array_t<double> vec(const Vec3& x) {
    return arr(std::vector<double>{x[0], x[1], x[2]});
  }
  static Vec3 vec_of(const py::dict& d, const char* key) {
    std::vector<double> v;
    get(d, key, v);
    if (v.size() != 3) throw std::invalid_argument(std::string("checkpoint: bad ") + key);
    return Vec3(v[0], v[1], v[2]);
  }

  static py::dict save(const Scene& s) {
    py::dict d;
    const Particles& p = s.p;
    d["p_pos"] = arr(p.pos);
    d["p_vel"] = arr(p.vel);
    d["p_omega"] = arr(p.omega);
    d["p_force"] = arr(p.force);
    d["p_torque"] = arr(p.torque);
    d["p_radius"] = arr(p.radius);
    d["p_mass"] = arr(p.mass);
    d["p_inertia"] = arr(p.inertia);
    d["p_inv_mass"] = arr(p.inv_mass);
    d["p_inv_inertia"] = arr(p.inv_inertia);
    std::vector<double> sc = {static_cast<double>(s.periodic),
                              static_cast<double>(static_cast<int>(s.model)),
                              s.linear.young,
                              s.linear.stiffness_ratio,
                              s.linear.tan_phi,
                              s.linear.beta,
                              s.hertz.e_star,
                              s.hertz.g_star,
                              s.hertz.tan_phi,
                              s.hertz.beta,
                              s.dt,
                              s.local_damping,
                              static_cast<double>(s.rotations),
                              static_cast<double>(s.track_energy),
                              static_cast<double>(s.check_stability),
                              s.nparams.skin,
                              s.nparams.range,
                              s.nparams.wall_range,
                              s.user_range,
                              static_cast<double>(s.step_count),
                              s.time,
                              static_cast<double>(s.rebuilds),
                              s.energy.friction,
                              s.energy.viscous,
                              s.energy.local_damping,
                              s.energy.boundary_work,
                              static_cast<double>(s.forces_valid_),
                              static_cast<double>(s.force_rebuild_),
                              s.max_cut_,
                              static_cast<double>(s.servo_viscous_cap),
                              static_cast<double>(s.servo_capped_steps)};
    d["scalars"] = arr(sc);
    d["gravity"] = vec(s.gravity);
    d["cell_h"] = mat(s.cell.h);
    d["cell_L"] = mat(s.cell.L);
    d["walls"] =
        arr(std::vector<double>{s.walls.lo[0], s.walls.lo[1], s.walls.lo[2], s.walls.hi[0],
                                s.walls.hi[1], s.walls.hi[2], s.walls.vlo[0], s.walls.vlo[1],
                                s.walls.vlo[2], s.walls.vhi[0], s.walls.vhi[1], s.walls.vhi[2]});
    d["wall_force"] = arr(std::vector<double>(s.walls.force.begin(), s.walls.force.end()));
    std::vector<double> ctl;
    for (const auto& a : s.control.axis) {
      ctl.insert(ctl.end(), {static_cast<double>(a.mode), a.strain_rate, a.stress, a.gain,
                             a.max_rate, a.stress_scale, a.integral_time, a.integral});
    }
    d["control"] = arr(ctl);
    const PairTable& t = s.pairs;
    d["t_a"] = arr(t.a);
    d["t_b"] = arr(t.b);
    d["t_shift"] = arr(t.shift);
    d["t_shear"] = arr(t.shear);
    d["t_flags"] = arr(t.flags);
    d["t_fn"] = arr(t.fn);
    {  // (the checkpoint keeps the flat (P,3), (P,3), (P,2) arrays)
      std::vector<double> f, c, m;
      for (const PairOut& o : t.out) {
        f.insert(f.end(), o.force, o.force + 3);
        c.insert(c.end(), o.couple, o.couple + 3);
        m.insert(m.end(), o.arm, o.arm + 2);
      }
      d["t_force"] = arr(f);
      d["t_couple"] = arr(c);
      d["t_arm"] = arr(m);
    }
    d["t_cap_force"] = arr(t.cap_force);
    d["t_volume"] = arr(t.volume);
    d["t_filling"] = arr(t.filling);
    d["t_a_start"] = arr(t.a_start);
    d["t_b_start"] = arr(t.b_start);
    d["t_b_list"] = arr(t.b_list);
    d["t_wet"] = static_cast<int>(t.wet);
    const WallTable& w = s.wall_contacts;
    d["w_particle"] = arr(w.particle);
    d["w_wall"] = arr(w.wall);
    d["w_fn"] = arr(w.fn);
    d["w_start"] = arr(w.start);
    d["wet_scalars"] = arr(std::vector<double>{
        static_cast<double>(static_cast<int>(s.wet.model)), static_cast<double>(s.wet.drying),
        s.wet.suction, s.wet.min_bridge_volume, s.wet.young_laplace.gamma,
        s.wet.young_laplace.theta, s.wet.constant.f0, s.wet.constant.delta_max, s.wet.richefeu.c});
    d["wet_reservoir"] = arr(s.wet.reservoir);
    d["pos_at_build"] = arr(s.pos_at_build_);
    d["h_at_build"] = mat(s.h_at_build_);
    d["lo_at_build"] = vec(s.lo_at_build_);
    d["hi_at_build"] = vec(s.hi_at_build_);
    d["damp_force"] = arr(s.damp_force_);
    d["damp_torque"] = arr(s.damp_torque_);
    d["stress_now"] = mat(s.stress_now_);
    return d;
  }

  static void load(Scene& s, const py::dict& d, const capillary::YLTableData* table) {
    Particles& p = s.p;
    get(d, "p_radius", p.radius);
    p.n = static_cast<Index>(p.radius.size());
    get(d, "p_pos", p.pos);
    get(d, "p_vel", p.vel);
    get(d, "p_omega", p.omega);
    get(d, "p_force", p.force);
    get(d, "p_torque", p.torque);
    get(d, "p_mass", p.mass);
    get(d, "p_inertia", p.inertia);
    get(d, "p_inv_mass", p.inv_mass);
    get(d, "p_inv_inertia", p.inv_inertia);
    std::vector<double> sc;
    get(d, "scalars", sc);
    // (29: written before the servo's viscous cap, which such a checkpoint leaves on)
    if (sc.size() != 29 && sc.size() != 31) throw std::invalid_argument("checkpoint: bad scalars");
    size_t k = 0;
    s.periodic = sc[k++] != 0;
    s.model = static_cast<ContactModel>(static_cast<int>(sc[k++]));
    s.linear = {sc[k], sc[k + 1], sc[k + 2], sc[k + 3]};
    k += 4;
    s.hertz = {sc[k], sc[k + 1], sc[k + 2], sc[k + 3]};
    k += 4;
    s.dt = sc[k++];
    s.local_damping = sc[k++];
    s.rotations = sc[k++] != 0;
    s.track_energy = sc[k++] != 0;
    s.check_stability = sc[k++] != 0;
    s.nparams.skin = sc[k++];
    s.nparams.range = sc[k++];
    s.nparams.wall_range = sc[k++];
    s.user_range = sc[k++];
    s.step_count = static_cast<Index>(sc[k++]);
    s.time = sc[k++];
    s.rebuilds = static_cast<Index>(sc[k++]);
    s.energy.friction = sc[k++];
    s.energy.viscous = sc[k++];
    s.energy.local_damping = sc[k++];
    s.energy.boundary_work = sc[k++];
    s.forces_valid_ = sc[k++] != 0;
    s.force_rebuild_ = sc[k++] != 0;
    s.max_cut_ = sc[k++];
    if (sc.size() == 31) {
      s.servo_viscous_cap = sc[k++] != 0;
      s.servo_capped_steps = static_cast<Index>(sc[k++]);
    }
    s.gravity = vec_of(d, "gravity");
    s.cell.h = mat_of(d, "cell_h");
    s.cell.L = mat_of(d, "cell_L");
    std::vector<double> wv;
    get(d, "walls", wv);
    for (int q = 0; q < 3; ++q) {
      s.walls.lo[q] = wv[q];
      s.walls.hi[q] = wv[3 + q];
      s.walls.vlo[q] = wv[6 + q];
      s.walls.vhi[q] = wv[9 + q];
    }
    get(d, "wall_force", wv);
    for (int q = 0; q < 6; ++q) s.walls.force[q] = wv[q];
    std::vector<double> ctl;
    get(d, "control", ctl);
    const size_t per = ctl.size() / 3;  // 6 (before the PI servo) or 8 values per axis
    if (ctl.size() != 18 && ctl.size() != 24) throw std::runtime_error("checkpoint: control");
    for (int q = 0; q < 3; ++q) {
      auto& a = s.control.axis[q];
      const double* c = ctl.data() + per * q;
      a.mode = static_cast<AxisControl::Mode>(static_cast<int>(c[0]));
      a.strain_rate = c[1];
      a.stress = c[2];
      a.gain = c[3];
      a.max_rate = c[4];
      a.stress_scale = c[5];
      a.integral_time = per == 8 ? c[6] : 0.0;
      a.integral = per == 8 ? c[7] : 0.0;
    }
    PairTable& t = s.pairs;
    t.wet = d["t_wet"].cast<int>() != 0;
    get(d, "t_a", t.a);
    get(d, "t_b", t.b);
    get(d, "t_shift", t.shift);
    get(d, "t_shear", t.shear);
    get(d, "t_flags", t.flags);
    get(d, "t_fn", t.fn);
    {
      std::vector<double> f, c, m;
      get(d, "t_force", f);
      get(d, "t_couple", c);
      get(d, "t_arm", m);
      const size_t np = f.size() / 3;
      if (f.size() != 3 * np || c.size() != 3 * np || m.size() != 2 * np)
        throw std::runtime_error("checkpoint: pair outputs");
      t.out.assign(np, PairOut{});
      for (size_t k = 0; k < np; ++k) {
        for (int q = 0; q < 3; ++q) {
          t.out[k].force[q] = f[3 * k + q];
          t.out[k].couple[q] = c[3 * k + q];
        }
        t.out[k].arm[0] = m[2 * k];
        t.out[k].arm[1] = m[2 * k + 1];
      }
    }
    get(d, "t_cap_force", t.cap_force);
    get(d, "t_volume", t.volume);
    get(d, "t_filling", t.filling);
    get(d, "t_a_start", t.a_start);
    get(d, "t_b_start", t.b_start);
    get(d, "t_b_list", t.b_list);
    WallTable& w = s.wall_contacts;
    get(d, "w_particle", w.particle);
    get(d, "w_wall", w.wall);
    get(d, "w_fn", w.fn);
    get(d, "w_start", w.start);
    std::vector<double> ws;
    get(d, "wet_scalars", ws);
    auto& wet = s.wet;
    wet.model = static_cast<CapillaryModel>(static_cast<int>(ws[0]));
    wet.drying = ws[1] != 0;
    wet.suction = ws[2];
    wet.min_bridge_volume = ws[3];
    wet.set_parameters(ws[4], ws[5], table, ws[6], ws[7], ws[8]);
    if (wet.model == CapillaryModel::kYoungLaplaceTable && !table)
      throw std::invalid_argument("checkpoint: the young_laplace_table law needs its table");
    get(d, "wet_reservoir", wet.reservoir);
    get(d, "pos_at_build", s.pos_at_build_);
    s.h_at_build_ = mat_of(d, "h_at_build");
    s.lo_at_build_ = vec_of(d, "lo_at_build");
    s.hi_at_build_ = vec_of(d, "hi_at_build");
    get(d, "damp_force", s.damp_force_);
    get(d, "damp_torque", s.damp_torque_);
    s.stress_now_ = mat_of(d, "stress_now");
    // consistency of the sizes that the loops index
    const size_t n = static_cast<size_t>(p.n), np = t.a.size();
    if (p.pos.size() != 3 * n || p.vel.size() != 3 * n || p.mass.size() != n || t.b.size() != np ||
        t.shear.size() != 3 * np || t.a_start.size() != n + 1 || t.b_start.size() != n + 1 ||
        t.b_list.size() != np || t.out.size() != np ||
        (t.wet && (t.cap_force.size() != np || t.volume.size() != np)))
      throw std::invalid_argument("checkpoint: inconsistent array sizes (corrupt file?)");
  }
};

namespace bindings {
void export_checkpoint(py::module_& m) {
  m.def("checkpoint_save", &SceneCheckpoint::save, py::arg("scene"));
  m.def("checkpoint_load", &SceneCheckpoint::load, py::arg("scene"), py::arg("state"),
        py::arg("table").none(true));
}
}  // namespace bindings
}  // namespace wetdem
