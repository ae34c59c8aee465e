// Boundary control per axis: an imposed strain rate, or a stress target reached by a
// proportional servo on the strain rate. Strain rates and stresses compression positive.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace wetdem {

constexpr double kNoCap = std::numeric_limits<double>::infinity();

struct AxisControl {
  enum Mode { kStrainRate = 0, kStress = 1 } mode = kStrainRate;
  double strain_rate = 0;    // imposed rate [1/s] (kStrainRate), compression positive
  double stress = 0;         // target stress [Pa] (kStress), compression positive
  double gain = 0;           // [1/s] rate per unit relative stress error (kStress)
  double max_rate = 0;       // cap on |rate| [1/s] (kStress)
  double stress_scale = 1;   // [Pa] relative error = (target - measured) / stress_scale
  double integral_time = 0;  // [s] integral action time T_i of a PI servo (0: proportional)
  double integral = 0;       // (1/T_i) * integral of the relative error over time [-]

  // Strain rate to apply next, from the stress measured now along this axis:
  // g * (e + integral), clipped to +-max_rate, with g = min(gain, cap) (see Scene::apply_control).
  double rate(double measured, double cap = kNoCap) const {
    if (mode == kStrainRate) return strain_rate;
    const double r = std::min(gain, cap) * ((stress - measured) / stress_scale + integral);
    return std::clamp(r, -max_rate, max_rate);
  }

  // One step of the integral action (PI servo), before rate(): the proportional servo alone
  // keeps a steady error while the sample deforms (the rate it must follow over its gain).
  // Conditional integration: not while the rate is saturated in the error's direction.
  void integrate(double measured, double dt, double cap = kNoCap) {
    if (mode != kStress || integral_time <= 0) return;
    const double e = (stress - measured) / stress_scale;
    const double r = std::min(gain, cap) * (e + integral);
    if ((r >= max_rate && e > 0) || (r <= -max_rate && e < 0)) return;
    integral += e * dt / integral_time;
  }
};

struct BoundaryControl {
  std::array<AxisControl, 3> axis{};
  bool any_stress() const {
    for (const auto& a : axis)
      if (a.mode == AxisControl::kStress) return true;
    return false;
  }
};

}  // namespace wetdem
