#pragma once

/// @file
/// Which analysis formulation turns a constraint row into the QP row, and the per-row state
/// (activation memory, frozen gains) that goes with it.

#include "odilab/analysis/formulations.hpp"

#include <string_view>
#include <variant>

namespace odilab::controller {

/// The formulation of a constraint's rows (one per constraint, one instance per row).
enum class FormulationKind {
  kAdaptiveOdi,         ///< "adaptive": adaptive gains with nonlinear gains (eqs. 27-29)
  kVelocityDamper,      ///< "damper": velocity damper with fixed alpha (eq. 19)
  kVelocityDamperAuto,  ///< "damper-auto": velocity damper with automatic damping
  kViability,           ///< "viability": constant deceleration with switching (eq. 21)
  kExponentialCbf,      ///< "cbf": exponential CBF with fixed poles
  kVelocityOdi,         ///< "velocity-odi": first-order ODI for velocity rows (eq. 23)
};

/// "adaptive", "damper", "damper-auto", "viability", "cbf", "velocity-odi".
std::string_view to_string(FormulationKind kind);
/// Parses the names of to_string(); throws core::InvalidInput naming `parameter` otherwise.
FormulationKind parse_formulation_kind(std::string_view text,
                                       std::string_view parameter = "formulation");

/// A formulation and its parameters. Only the member of `kind` is used. Position rows take
/// every kind but kVelocityOdi; velocity rows take kVelocityOdi only.
struct FormulationConfig {
  FormulationKind kind = FormulationKind::kAdaptiveOdi;
  analysis::AdaptiveOdiParameters adaptive;
  analysis::VelocityDamperParameters damper;  ///< automatic_damping is set from `kind`
  analysis::ViabilityParameters viability;
  analysis::ExponentialCbfParameters cbf;
  double gamma = 10.0;  ///< velocity ODI [1/s], > 0
};

/// One row's formulation instance. Construction validates the parameters (throws
/// core::InvalidInput naming the parameter, as the analysis formulations do).
class RowFormulation {
 public:
  explicit RowFormulation(const FormulationConfig& config);
  /// The row bound of this tick (updates the activation memory).
  analysis::RowBound update(const analysis::ConstraintState& state);
  void reset();
  FormulationKind kind() const noexcept { return kind_; }
  /// True for kVelocityOdi.
  bool is_velocity() const noexcept { return kind_ == FormulationKind::kVelocityOdi; }

 private:
  FormulationKind kind_;
  std::variant<analysis::AdaptiveOdiFormulation, analysis::VelocityDamperFormulation,
               analysis::ViabilityFormulation, analysis::ExponentialCbfFormulation,
               analysis::VelocityOdiFormulation>
      formulation_;
};

}  // namespace odilab::controller
