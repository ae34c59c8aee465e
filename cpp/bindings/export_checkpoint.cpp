// Exact checkpoint of a Scene: every field that influences the next step, as NumPy arrays, so
// that a loaded scene continues bit-identically with the uninterrupted run.
//
// Loading trusts nothing: every array's dtype and size (from the particle and pair counts, wet
// or dry, walls or periodic, energy tracking), every index, the CSR tables, the enums and the
// scalars' physical ranges are checked on a staging copy before the target scene is touched,
// and a failure raises std::invalid_argument (Python ValueError) naming the field. The core
// itself trusts its state (scene.hpp); a checkpoint is the one way a file reaches it.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>

#include "exports.hpp"
#include "wetdem/capillary/table.hpp"
#include "wetdem/scene.hpp"

namespace py = pybind11;

namespace wetdem {

namespace {

// ------------------------------------------------------------------ validation helpers
[[noreturn]] void fail(const std::string& what) {
  throw std::invalid_argument("checkpoint field " + what);
}

std::string num(double x) {
  std::ostringstream o;
  o.precision(7);
  o << x;
  return o.str();
}

template <class T>
struct DType;
template <>
struct DType<double> {
  static constexpr char kind = 'f';
  static constexpr const char* name = "float64";
};
template <>
struct DType<std::int64_t> {
  static constexpr char kind = 'i';
  static constexpr const char* name = "int64";
};
template <>
struct DType<std::int32_t> {
  static constexpr char kind = 'i';
  static constexpr const char* name = "int32";
};
template <>
struct DType<std::int8_t> {
  static constexpr char kind = 'i';
  static constexpr const char* name = "int8";
};
template <>
struct DType<std::uint8_t> {
  static constexpr char kind = 'u';
  static constexpr const char* name = "uint8";
};

// A 1-D array of exactly T's dtype (any byte order): a checkpoint is exact, so a converted
// array (float32 positions, float indices) is not one, and casting would wrap or truncate.
template <class T>
void get(const py::dict& d, const char* key, std::vector<T>& v) {
  if (!d.contains(key)) fail(std::string(key) + " is missing");
  py::object o = d[key];
  if (!py::isinstance<py::array>(o))
    fail(std::string(key) + " is a " +
         std::string(py::str(py::type::handle_of(o).attr("__name__"))) + ", expected a 1-D " +
         DType<T>::name + " array");
  auto a = py::reinterpret_borrow<py::array>(o);
  const py::dtype dt = a.dtype();
  if (dt.kind() != DType<T>::kind || dt.itemsize() != static_cast<py::ssize_t>(sizeof(T)))
    fail(std::string(key) + " has dtype " + std::string(py::str(dt)) + ", expected " +
         DType<T>::name);
  if (a.ndim() != 1)
    fail(std::string(key) + " has " + std::to_string(a.ndim()) + " dimensions, expected a 1-D " +
         DType<T>::name + " array");
  auto c = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!c) throw py::error_already_set();
  v.assign(c.data(), c.data() + c.size());
}

void size_is(const char* key, size_t got, size_t want, const std::string& per) {
  if (got != want)
    fail(std::string(key) + " has " + std::to_string(got) + " values, expected " +
         std::to_string(want) + " (" + per + ")");
}

void all_finite(const char* key, const std::vector<double>& v) {
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      fail(std::string(key) + "[" + std::to_string(i) + "] = " + num(v[i]) +
           ", expected a finite value");
}

void all_at_least(const char* key, const std::vector<double>& v, double lo, bool open,
                  const char* what) {
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]) || v[i] < lo || (open && v[i] == lo))
      fail(std::string(key) + "[" + std::to_string(i) + "] = " + num(v[i]) + ", expected " + what);
}

std::vector<double> read(const py::dict& d, const char* key, size_t want, const char* per) {
  std::vector<double> v;
  get(d, key, v);
  size_is(key, v.size(), want, per);
  all_finite(key, v);
  return v;
}

Mat3 mat_of(const py::dict& d, const char* key) {
  const auto v = read(d, key, 9, "a 3 x 3 matrix, row-major");
  Mat3 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = v[3 * r + c];
  return m;
}

Vec3 vec_of(const py::dict& d, const char* key) {
  const auto v = read(d, key, 3, "a 3-vector");
  return Vec3(v[0], v[1], v[2]);
}

// Named entries of the packed scalar arrays ("scalars[10] (dt) = -8e-06, expected > 0").
struct Packed {
  const char* key;
  const std::vector<double>& v;
  const char* const* names;
  std::string at(size_t i) const {
    return std::string(key) + "[" + std::to_string(i) + "] (" + names[i] + ") = " + num(v[i]);
  }
  double real(size_t i) const {
    if (!std::isfinite(v[i])) fail(at(i) + ", expected a finite value");
    return v[i];
  }
  double nonneg(size_t i) const {
    if (!(std::isfinite(v[i]) && v[i] >= 0)) fail(at(i) + ", expected finite and >= 0");
    return v[i];
  }
  double pos(size_t i) const {
    if (!(std::isfinite(v[i]) && v[i] > 0)) fail(at(i) + ", expected finite and > 0");
    return v[i];
  }
  bool flag(size_t i) const {
    if (v[i] != 0.0 && v[i] != 1.0) fail(at(i) + ", expected 0 or 1");
    return v[i] != 0.0;
  }
  int choice(size_t i, int hi) const {  // an integer in [0, hi]
    if (!(v[i] >= 0 && v[i] <= hi && v[i] == std::floor(v[i])))
      fail(at(i) + ", expected an integer in [0, " + std::to_string(hi) + "]");
    return static_cast<int>(v[i]);
  }
  Index count(size_t i) const {  // a whole number a double holds exactly
    if (!(v[i] >= 0 && v[i] <= 9007199254740992.0 && v[i] == std::floor(v[i])))
      fail(at(i) + ", expected a whole number in [0, 2^53]");
    return static_cast<Index>(v[i]);
  }
};

constexpr const char* kScalarNames[] = {"periodic",
                                        "model",
                                        "linear young",
                                        "linear stiffness_ratio",
                                        "linear tan_phi",
                                        "linear beta",
                                        "hertz e_star",
                                        "hertz g_star",
                                        "hertz tan_phi",
                                        "hertz beta",
                                        "dt",
                                        "local_damping",
                                        "rotations",
                                        "track_energy",
                                        "check_stability",
                                        "skin",
                                        "range",
                                        "wall_range",
                                        "user_range",
                                        "step",
                                        "time",
                                        "rebuilds",
                                        "energy friction",
                                        "energy viscous",
                                        "energy local_damping",
                                        "energy boundary_work",
                                        "forces_valid",
                                        "force_rebuild",
                                        "max_cut",
                                        "servo_viscous_cap",
                                        "servo_capped_steps"};
constexpr const char* kWetNames[] = {"model", "drying", "suction",   "min_bridge_volume", "gamma",
                                     "theta", "f0",     "delta_max", "richefeu_c"};
constexpr const char* kControlNames[] = {
    "axis 0 mode",     "axis 0 strain_rate",  "axis 0 stress",        "axis 0 gain",
    "axis 0 max_rate", "axis 0 stress_scale", "axis 0 integral_time", "axis 0 integral",
    "axis 1 mode",     "axis 1 strain_rate",  "axis 1 stress",        "axis 1 gain",
    "axis 1 max_rate", "axis 1 stress_scale", "axis 1 integral_time", "axis 1 integral",
    "axis 2 mode",     "axis 2 strain_rate",  "axis 2 stress",        "axis 2 gain",
    "axis 2 max_rate", "axis 2 stress_scale", "axis 2 integral_time", "axis 2 integral"};
constexpr const char* kControlNames6[] = {
    "axis 0 mode",     "axis 0 strain_rate",  "axis 0 stress",   "axis 0 gain",
    "axis 0 max_rate", "axis 0 stress_scale", "axis 1 mode",     "axis 1 strain_rate",
    "axis 1 stress",   "axis 1 gain",         "axis 1 max_rate", "axis 1 stress_scale",
    "axis 2 mode",     "axis 2 strain_rate",  "axis 2 stress",   "axis 2 gain",
    "axis 2 max_rate", "axis 2 stress_scale"};

// Indices of `key` in [0, n) ("a particle index in [0, 60)").
template <class T>
void indices_below(const char* key, const std::vector<T>& v, Index n, const char* what) {
  for (size_t i = 0; i < v.size(); ++i)
    if (v[i] < 0 || static_cast<Index>(v[i]) >= n)
      fail(std::string(key) + "[" + std::to_string(i) + "] = " + std::to_string(v[i]) +
           ", expected " + what + " in [0, " + std::to_string(n) + ")");
}

// `start` (n + 1) must be the CSR index of the sorted keys `key`: start[i] = #(key < i).
template <class K>
void csr_of(const char* start_key, const std::vector<Index>& start, const char* key,
            const std::vector<K>& keys, size_t n) {
  size_is(start_key, start.size(), n + 1,
          "one per particle plus one; p_radius has " + std::to_string(n));
  std::vector<Index> want(n + 1, 0);
  for (K k : keys) ++want[static_cast<size_t>(k) + 1];
  for (size_t i = 0; i < n; ++i) want[i + 1] += want[i];
  for (size_t i = 0; i <= n; ++i)
    if (start[i] != want[i])
      fail(std::string(start_key) + "[" + std::to_string(i) + "] = " + std::to_string(start[i]) +
           ", expected " + std::to_string(want[i]) + " (the CSR start of particle " +
           std::to_string(i) + " in " + key + "; starts must run from 0 to " +
           std::to_string(keys.size()) + ")");
}

}  // namespace

struct SceneCheckpoint {
  template <class T>
  static py::array_t<T> arr(const std::vector<T>& v) {
    py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
    if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(T));
    return a;
  }
  static py::array_t<double> mat(const Mat3& m) {
    std::vector<double> v(9);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) v[3 * r + c] = m(r, c);
    return arr(v);
  }
  static py::array_t<double> vec(const Vec3& x) {
    return arr(std::vector<double>{x[0], x[1], x[2]});
  }

  static py::dict save(Scene& s) {
    s.settle_bridge_shapes();  // (the filling angles, and volumes under suction, of now)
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

  // Reads and checks every field into `t`, a default scene (the staging copy).
  static void parse(Scene& t, const py::dict& d, const capillary::YLTableData* table) {
    Particles& p = t.p;
    get(d, "p_radius", p.radius);
    if (p.radius.empty()) fail("p_radius has 0 values, expected at least 1 (one per particle)");
    if (p.radius.size() >= (size_t{1} << 31))
      fail("p_radius has " + std::to_string(p.radius.size()) + " values, more than 2^31 - 1");
    p.n = static_cast<Index>(p.radius.size());
    const size_t n = p.radius.size();
    all_at_least("p_radius", p.radius, 0.0, true, "a finite radius > 0 [m]");
    const std::string of_n = "; p_radius has " + std::to_string(n);
    auto per_particle = [&](const char* key, std::vector<double>& v, size_t k, const char* per) {
      get(d, key, v);
      size_is(key, v.size(), k * n, per + of_n);
      all_finite(key, v);
    };
    per_particle("p_pos", p.pos, 3, "3 per particle");
    per_particle("p_vel", p.vel, 3, "3 per particle");
    per_particle("p_omega", p.omega, 3, "3 per particle");
    per_particle("p_force", p.force, 3, "3 per particle");
    per_particle("p_torque", p.torque, 3, "3 per particle");
    per_particle("p_mass", p.mass, 1, "one per particle");
    per_particle("p_inertia", p.inertia, 1, "one per particle");
    per_particle("p_inv_mass", p.inv_mass, 1, "one per particle");
    per_particle("p_inv_inertia", p.inv_inertia, 1, "one per particle");
    all_at_least("p_mass", p.mass, 0.0, true, "a finite mass > 0 [kg]");
    all_at_least("p_inertia", p.inertia, 0.0, true, "a finite moment of inertia > 0 [kg m^2]");
    // homogeneous spheres (Particles::set_density): I = 2/5 m R^2, and the inverses
    auto near = [](double x, double y) { return std::abs(x - y) <= 1e-12 * std::abs(y); };
    for (size_t i = 0; i < n; ++i) {
      const double r = p.radius[i], m = p.mass[i];
      if (!near(p.inertia[i], 0.4 * m * r * r))
        fail("p_inertia[" + std::to_string(i) + "] = " + num(p.inertia[i]) +
             ", expected 2/5 m R^2 = " + num(0.4 * m * r * r) + " (p_mass, p_radius)");
      if (!near(p.inv_mass[i], 1.0 / m))
        fail("p_inv_mass[" + std::to_string(i) + "] = " + num(p.inv_mass[i]) +
             ", expected 1 / p_mass = " + num(1.0 / m));
      if (!near(p.inv_inertia[i], 1.0 / p.inertia[i]))
        fail("p_inv_inertia[" + std::to_string(i) + "] = " + num(p.inv_inertia[i]) +
             ", expected 1 / p_inertia = " + num(1.0 / p.inertia[i]));
    }

    std::vector<double> sc;
    get(d, "scalars", sc);
    // (29: written before the servo's viscous cap, which such a checkpoint leaves on)
    if (sc.size() != 29 && sc.size() != 31)
      fail("scalars has " + std::to_string(sc.size()) + " values, expected 31 (or 29)");
    const Packed S{"scalars", sc, kScalarNames};
    t.periodic = S.flag(0);
    t.model = static_cast<ContactModel>(S.choice(1, 1));
    t.linear = {S.nonneg(2), S.nonneg(3), S.nonneg(4), S.nonneg(5)};
    t.hertz = {S.nonneg(6), S.nonneg(7), S.nonneg(8), S.nonneg(9)};
    if (t.model == ContactModel::kLinear) {
      S.pos(2);
    } else {
      S.pos(6);
      S.pos(7);
    }
    t.dt = S.pos(10);
    t.local_damping = S.nonneg(11);
    if (t.local_damping >= 1.0) fail(S.at(11) + ", expected in [0, 1)");
    t.rotations = S.flag(12);
    t.track_energy = S.flag(13);
    t.check_stability = S.flag(14);
    t.nparams.skin = S.pos(15);
    t.nparams.range = S.nonneg(16);
    t.nparams.wall_range = S.nonneg(17);
    t.user_range = S.nonneg(18);
    t.step_count = S.count(19);
    t.time = S.nonneg(20);
    t.rebuilds = S.count(21);
    t.energy.friction = S.real(22);
    t.energy.viscous = S.real(23);
    t.energy.local_damping = S.real(24);
    t.energy.boundary_work = S.real(25);
    t.forces_valid_ = S.flag(26);
    t.force_rebuild_ = S.flag(27);
    t.max_cut_ = S.nonneg(28);
    if (sc.size() == 31) {
      t.servo_viscous_cap = S.flag(29);
      t.servo_capped_steps = S.count(30);
    }
    t.gravity = vec_of(d, "gravity");
    t.cell.h = mat_of(d, "cell_h");
    t.cell.L = mat_of(d, "cell_L");
    if (t.periodic && !(t.cell.h.determinant() > 0))
      fail("cell_h has det = " + num(t.cell.h.determinant()) +
           ", expected > 0 (the right-handed cell vectors of a periodic cell)");
    {
      const auto wv = read(d, "walls", 12, "lo, hi, vlo, vhi of the box");
      for (int q = 0; q < 3; ++q) {
        t.walls.lo[q] = wv[q];
        t.walls.hi[q] = wv[3 + q];
        t.walls.vlo[q] = wv[6 + q];
        t.walls.vhi[q] = wv[9 + q];
        if (!t.periodic && !(t.walls.hi[q] > t.walls.lo[q]))
          fail("walls: upper wall " + num(t.walls.hi[q]) + " is not above lower wall " +
               num(t.walls.lo[q]) + " along axis " + std::to_string(q));
      }
      const auto wf = read(d, "wall_force", 6, "one per wall");
      for (int q = 0; q < 6; ++q) t.walls.force[q] = wf[q];
    }
    {
      std::vector<double> ctl;
      get(d, "control", ctl);
      // 6 (before the PI servo) or 8 values per axis
      if (ctl.size() != 18 && ctl.size() != 24)
        fail("control has " + std::to_string(ctl.size()) + " values, expected 24 (8 per axis)");
      const size_t per = ctl.size() / 3;
      const Packed C{"control", ctl, per == 8 ? kControlNames : kControlNames6};
      for (int q = 0; q < 3; ++q) {
        auto& a = t.control.axis[q];
        const size_t o = per * q;
        a.mode = static_cast<AxisControl::Mode>(C.choice(o, 1));
        a.strain_rate = C.real(o + 1);
        a.stress = C.real(o + 2);
        a.gain = C.nonneg(o + 3);
        a.max_rate = C.nonneg(o + 4);
        a.stress_scale = C.pos(o + 5);
        a.integral_time = per == 8 ? C.nonneg(o + 6) : 0.0;
        a.integral = per == 8 ? C.real(o + 7) : 0.0;
      }
    }

    // sphere-sphere pairs
    PairTable& pt = t.pairs;
    {
      if (!d.contains("t_wet")) fail("t_wet is missing");
      py::object o = d["t_wet"];
      bool ok = py::isinstance<py::int_>(o);  // (bool included)
      if (!ok && py::isinstance<py::array>(o)) {
        auto a = py::reinterpret_borrow<py::array>(o);
        const char k = a.dtype().kind();
        ok = a.ndim() == 0 && (k == 'i' || k == 'u' || k == 'b');
      }
      if (!ok) fail("t_wet is not an integer flag (0 or 1)");
      const long long w = o.cast<long long>();
      if (w != 0 && w != 1) fail("t_wet = " + std::to_string(w) + ", expected 0 or 1");
      pt.wet = w != 0;
    }
    get(d, "t_a", pt.a);
    const size_t np = pt.a.size();
    const std::string of_np = "; t_a has " + std::to_string(np);
    auto per_pair = [&](const char* key, auto& v, size_t k, const char* per) {
      get(d, key, v);
      size_is(key, v.size(), k * np, per + of_np);
    };
    per_pair("t_b", pt.b, 1, "one per pair");
    indices_below("t_a", pt.a, p.n, "a particle index");
    indices_below("t_b", pt.b, p.n, "a particle index");
    for (size_t k = 0; k < np; ++k) {
      if (pt.a[k] == pt.b[k])
        fail("t_b[" + std::to_string(k) + "] = t_a[" + std::to_string(k) +
             "] = " + std::to_string(pt.a[k]) + ", a particle paired with itself");
      if (k > 0 && (pt.a[k] < pt.a[k - 1] || (pt.a[k] == pt.a[k - 1] && pt.b[k] <= pt.b[k - 1])))
        fail("t_a, t_b: pair " + std::to_string(k) + " (" + std::to_string(pt.a[k]) + ", " +
             std::to_string(pt.b[k]) + ") is not after pair " + std::to_string(k - 1) + " (" +
             std::to_string(pt.a[k - 1]) + ", " + std::to_string(pt.b[k - 1]) +
             "): pairs must be sorted by (a, b), each once");
    }
    per_pair("t_shift", pt.shift, 3, "3 per pair");
    for (size_t k = 0; k < pt.shift.size(); ++k) {
      const int sh = pt.shift[k];
      if (t.periodic ? (sh < -1 || sh > 1) : sh != 0)
        fail("t_shift[" + std::to_string(k) + "] = " + std::to_string(sh) + ", expected " +
             (t.periodic ? "-1, 0 or 1 (periodic image)" : "0 (no periodic image in a box)"));
    }
    per_pair("t_shear", pt.shear, 3, "3 per pair");
    all_finite("t_shear", pt.shear);
    per_pair("t_flags", pt.flags, 1, "one per pair");
    for (size_t k = 0; k < np; ++k)
      if (pt.flags[k] & ~(kInContact | kBridge | kEvent))
        fail("t_flags[" + std::to_string(k) + "] = " + std::to_string(int(pt.flags[k])) +
             ", expected a combination of 1 (contact), 2 (bridge), 4 (event)");
    per_pair("t_fn", pt.fn, 1, "one per pair");
    all_finite("t_fn", pt.fn);
    {
      std::vector<double> f, c, m;
      per_pair("t_force", f, 3, "3 per pair");
      per_pair("t_couple", c, 3, "3 per pair");
      per_pair("t_arm", m, 2, "2 per pair");
      all_finite("t_force", f);
      all_finite("t_couple", c);
      all_finite("t_arm", m);
      pt.out.assign(np, PairOut{});
      for (size_t k = 0; k < np; ++k) {
        for (int q = 0; q < 3; ++q) {
          pt.out[k].force[q] = f[3 * k + q];
          pt.out[k].couple[q] = c[3 * k + q];
        }
        pt.out[k].arm[0] = m[2 * k];
        pt.out[k].arm[1] = m[2 * k + 1];
      }
    }
    {
      const size_t k1 = pt.wet ? np : 0, k2 = pt.wet ? 2 * np : 0;
      const char* per1 = pt.wet ? "one per pair in a wet scene" : "none in a dry scene (t_wet 0)";
      const char* per2 = pt.wet ? "2 per pair in a wet scene" : "none in a dry scene (t_wet 0)";
      get(d, "t_cap_force", pt.cap_force);
      size_is("t_cap_force", pt.cap_force.size(), k1, per1 + of_np);
      all_finite("t_cap_force", pt.cap_force);
      get(d, "t_volume", pt.volume);
      size_is("t_volume", pt.volume.size(), k1, per1 + of_np);
      all_at_least("t_volume", pt.volume, 0.0, false, "a finite bridge volume >= 0 [m^3]");
      get(d, "t_filling", pt.filling);
      size_is("t_filling", pt.filling.size(), k2, per2 + of_np);
      all_finite("t_filling", pt.filling);
    }
    get(d, "t_a_start", pt.a_start);
    csr_of("t_a_start", pt.a_start, "t_a", pt.a, n);
    get(d, "t_b_start", pt.b_start);
    csr_of("t_b_start", pt.b_start, "t_b", pt.b, n);
    get(d, "t_b_list", pt.b_list);
    size_is("t_b_list", pt.b_list.size(), np, "one per pair" + of_np);
    {
      // b_list[b_start[i] .. b_start[i + 1]) are the pairs with b == i, in increasing order
      std::vector<Index> fill(pt.b_start.begin(), pt.b_start.end() - 1);
      for (size_t e = 0; e < np; ++e) {
        const size_t q = static_cast<size_t>(fill[static_cast<size_t>(pt.b[e])]++);
        if (pt.b_list[q] != static_cast<std::int32_t>(e))
          fail("t_b_list[" + std::to_string(q) + "] = " + std::to_string(pt.b_list[q]) +
               ", expected " + std::to_string(e) + " (the pairs of each particle b, in order)");
      }
    }

    // sphere-wall candidates: CSR by particle (walls); empty in a periodic cell
    WallTable& w = t.wall_contacts;
    get(d, "w_particle", w.particle);
    const size_t nw = w.particle.size();
    get(d, "w_wall", w.wall);
    const std::string of_nw = "one per sphere-wall candidate; w_particle has " + std::to_string(nw);
    size_is("w_wall", w.wall.size(), nw, of_nw);
    get(d, "w_fn", w.fn);
    size_is("w_fn", w.fn.size(), nw, of_nw);
    all_finite("w_fn", w.fn);
    get(d, "w_start", w.start);
    if (w.start.empty() && t.periodic) {
      size_is("w_particle", nw, 0, "none without a wall table (w_start empty)");
    } else {
      indices_below("w_particle", w.particle, p.n, "a particle index");
      indices_below("w_wall", w.wall, 6, "a wall id");
      for (size_t k = 1; k < nw; ++k)
        if (w.particle[k] < w.particle[k - 1] ||
            (w.particle[k] == w.particle[k - 1] && w.wall[k] <= w.wall[k - 1]))
          fail("w_particle, w_wall: candidate " + std::to_string(k) + " is not after candidate " +
               std::to_string(k - 1) +
               ": candidates must be sorted by (particle, wall), each once");
      csr_of("w_start", w.start, "w_particle", w.particle, n);
    }

    // the liquid
    {
      const auto ws = read(d, "wet_scalars", 9, "the capillary law's parameters");
      const Packed W{"wet_scalars", ws, kWetNames};
      auto& wet = t.wet;
      wet.model =
          static_cast<CapillaryModel>(W.choice(0, static_cast<int>(CapillaryModel::kConstant)));
      wet.drying = W.flag(1);
      wet.suction = W.nonneg(2);
      wet.min_bridge_volume = W.nonneg(3);
      const double gamma = W.nonneg(4), theta = W.nonneg(5);
      if (theta > 2.0 * std::atan(1.0)) fail(W.at(5) + ", expected a contact angle in [0, pi/2]");
      wet.set_parameters(gamma, theta, table, W.real(6), W.nonneg(7), W.real(8));
      if (wet.model == CapillaryModel::kYoungLaplaceTable && !table)
        fail(W.at(0) +
             " is the young_laplace_table law, which needs its table (a water of "
             "that law in the metadata)");
      if (pt.wet != wet.active())
        fail(std::string("t_wet = ") + (pt.wet ? "1" : "0") + " but wet_scalars[0] (model) = " +
             std::to_string(static_cast<int>(wet.model)) + (wet.active() ? " (wet)" : " (dry)"));
      get(d, "wet_reservoir", wet.reservoir);
      const bool need = wet.active() && !wet.by_suction();  // volume control
      if (need || !wet.reservoir.empty())
        size_is(
            "wet_reservoir", wet.reservoir.size(), n,
            (need ? "one per particle under volume control" : "one per particle, or none") + of_n);
      all_at_least("wet_reservoir", wet.reservoir, 0.0, false, "a finite volume >= 0 [m^3]");
    }

    // neighbour and energy bookkeeping
    per_particle("pos_at_build", t.pos_at_build_, 3, "3 per particle");
    t.h_at_build_ = mat_of(d, "h_at_build");
    if (t.periodic && !(t.h_at_build_.determinant() > 0))
      fail("h_at_build has det = " + num(t.h_at_build_.determinant()) + ", expected > 0");
    t.lo_at_build_ = vec_of(d, "lo_at_build");
    t.hi_at_build_ = vec_of(d, "hi_at_build");
    {
      // kept from the first force evaluation on, only when tracking the damping's work
      const bool tracks = t.track_energy && t.local_damping > 0;
      get(d, "damp_force", t.damp_force_);
      get(d, "damp_torque", t.damp_torque_);
      for (auto [key, v] :
           {std::pair<const char*, std::vector<double>*>{"damp_force", &t.damp_force_},
            {"damp_torque", &t.damp_torque_}}) {
        if (!tracks)
          size_is(key, v->size(), 0, "none without energy tracking and local damping");
        else if (t.forces_valid_ || !v->empty())
          size_is(key, v->size(), 3 * n,
                  "3 per particle with energy tracking and local damping" + of_n);
        all_finite(key, *v);
      }
    }
    t.stress_now_ = mat_of(d, "stress_now");
  }

  // Every field of the checkpoint goes to `s` (what save() writes; caches stay as they are).
  static void commit(Scene& s, Scene&& t, bool servo) {
    s.p = std::move(t.p);
    s.periodic = t.periodic;
    s.model = t.model;
    s.linear = t.linear;
    s.hertz = t.hertz;
    s.dt = t.dt;
    s.local_damping = t.local_damping;
    s.rotations = t.rotations;
    s.track_energy = t.track_energy;
    s.check_stability = t.check_stability;
    s.nparams = t.nparams;
    s.user_range = t.user_range;
    s.step_count = t.step_count;
    s.time = t.time;
    s.rebuilds = t.rebuilds;
    s.energy.friction = t.energy.friction;
    s.energy.viscous = t.energy.viscous;
    s.energy.local_damping = t.energy.local_damping;
    s.energy.boundary_work = t.energy.boundary_work;
    s.forces_valid_ = t.forces_valid_;
    s.shapes_stale_ = false;  // (save() settled them: the shapes are the state's)
    s.force_rebuild_ = t.force_rebuild_;
    s.max_cut_ = t.max_cut_;
    if (servo) {
      s.servo_viscous_cap = t.servo_viscous_cap;
      s.servo_capped_steps = t.servo_capped_steps;
    }
    s.gravity = t.gravity;
    s.cell.h = t.cell.h;
    s.cell.L = t.cell.L;
    s.walls.lo = t.walls.lo;
    s.walls.hi = t.walls.hi;
    s.walls.vlo = t.walls.vlo;
    s.walls.vhi = t.walls.vhi;
    s.walls.force = t.walls.force;
    s.control = t.control;
    s.pairs = std::move(t.pairs);
    s.wall_contacts = std::move(t.wall_contacts);
    s.wet = std::move(t.wet);
    s.pos_at_build_ = std::move(t.pos_at_build_);
    s.h_at_build_ = t.h_at_build_;
    s.lo_at_build_ = t.lo_at_build_;
    s.hi_at_build_ = t.hi_at_build_;
    s.damp_force_ = std::move(t.damp_force_);
    s.damp_torque_ = std::move(t.damp_torque_);
    s.stress_now_ = t.stress_now_;
  }

  // Atomic: the whole checkpoint is checked on a staging copy; `s` is unchanged on error.
  static void load(Scene& s, const py::dict& d, const capillary::YLTableData* table) {
    Scene t;
    parse(t, d, table);
    std::vector<double> sc;
    get(d, "scalars", sc);
    commit(s, std::move(t), sc.size() == 31);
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
