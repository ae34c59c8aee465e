// The liquid of a wet scene: which capillary law, how bridges are controlled (one uniform
// suction, or a liquid volume per bridge), how they are created (wetting or drying path), and
// the free liquid each particle holds between bridges under volume control.
#pragma once
#include <vector>

#include "capillary/closed_form.hpp"
#include "capillary/table.hpp"
#include "capillary/toroidal.hpp"
#include "capillary/young_laplace.hpp"

namespace wetdem {

enum class CapillaryModel {
  kNone = 0,
  kYoungLaplace,
  kYoungLaplaceTable,
  kToroidal,
  kWillett,
  kWillettSimple,
  kRabinovich,
  kSoulie,
  kRichefeu,
  kConstant,
};

// Laws whose bridges carry no state of their own: suction-controlled laws (volume follows the
// suction and the geometry) and the constant force (seed 002: f0 within delta_max).
inline bool suction_controlled(CapillaryModel m) {
  return m == CapillaryModel::kYoungLaplace || m == CapillaryModel::kYoungLaplaceTable ||
         m == CapillaryModel::kToroidal || m == CapillaryModel::kConstant;
}

struct Wet {
  CapillaryModel model = CapillaryModel::kNone;
  // Creation rule. Wetting path: a bridge forms only where two particles touch. Drying path
  // (suction control only): a bridge exists wherever the law has one at the current suction.
  // Either way a bridge survives the loss of contact and breaks past its rupture distance.
  bool drying = false;
  double suction = 0;            // [Pa], suction-controlled laws
  double min_bridge_volume = 0;  // [m^3] volume control: no bridge forms with less liquid
  // Volume control: free liquid held by each particle [m^3]. A broken bridge gives half its
  // volume to each of its two particles; a new bridge at a contact takes half of each
  // particle's free liquid. The total (bridges + free liquid) is conserved exactly.
  std::vector<double> reservoir;

  capillary::YoungLaplace young_laplace;
  capillary::YoungLaplaceTable table;
  capillary::Toroidal toroidal;
  capillary::Willett willett;
  capillary::WillettSimple willett_simple;
  capillary::Rabinovich rabinovich;
  capillary::Soulie soulie;
  capillary::Richefeu richefeu;
  capillary::ConstantForce constant;

  // Parameters of every law: surface tension [N/m], contact angle [rad], the exact-solution
  // table (not owned), seed 002's constant force f0 [N] within delta_max [m], Richefeu's c.
  void set_parameters(double gamma, double theta, const capillary::YLTableData* tab, double f0,
                      double delta_max, double richefeu_c) {
    young_laplace = {gamma, theta};
    table = {gamma, tab};
    toroidal = {gamma, theta};
    willett = {gamma, theta};
    willett_simple = {gamma, theta};
    rabinovich = {gamma, theta};
    soulie = {gamma, theta};
    richefeu = {gamma, theta, richefeu_c};
    constant = {f0, delta_max};
  }

  bool active() const { return model != CapillaryModel::kNone; }
  bool by_suction() const { return suction_controlled(model); }

  // Calls f(law) with the evaluator struct of the current model.
  template <class F>
  void visit(F&& f) const {
    switch (model) {
      case CapillaryModel::kYoungLaplace:
        f(young_laplace);
        break;
      case CapillaryModel::kYoungLaplaceTable:
        f(table);
        break;
      case CapillaryModel::kToroidal:
        f(toroidal);
        break;
      case CapillaryModel::kWillett:
        f(willett);
        break;
      case CapillaryModel::kWillettSimple:
        f(willett_simple);
        break;
      case CapillaryModel::kRabinovich:
        f(rabinovich);
        break;
      case CapillaryModel::kSoulie:
        f(soulie);
        break;
      case CapillaryModel::kRichefeu:
        f(richefeu);
        break;
      case CapillaryModel::kConstant:
        f(constant);
        break;
      case CapillaryModel::kNone:
        break;
    }
  }
};

// Stand-in law of a dry scene: the interaction loop compiles its capillary part away.
struct NoCapillary {};

}  // namespace wetdem
