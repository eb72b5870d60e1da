#include "odilab/controller/row_formulation.hpp"

#include "odilab/core/error.hpp"

#include <array>
#include <string>
#include <utility>

namespace odilab::controller {

namespace {

constexpr std::array<std::pair<FormulationKind, std::string_view>, 6> kNames{{
    {FormulationKind::kAdaptiveOdi, "adaptive"},
    {FormulationKind::kVelocityDamper, "damper"},
    {FormulationKind::kVelocityDamperAuto, "damper-auto"},
    {FormulationKind::kViability, "viability"},
    {FormulationKind::kExponentialCbf, "cbf"},
    {FormulationKind::kVelocityOdi, "velocity-odi"},
}};

using Formulation =
    std::variant<analysis::AdaptiveOdiFormulation, analysis::VelocityDamperFormulation,
                 analysis::ViabilityFormulation, analysis::ExponentialCbfFormulation,
                 analysis::VelocityOdiFormulation>;

/// The analysis formulation of `config.kind`, built (and so validated) from its parameters.
Formulation make_formulation(const FormulationConfig& config) {
  switch (config.kind) {
    case FormulationKind::kAdaptiveOdi:
      return analysis::AdaptiveOdiFormulation(config.adaptive);
    case FormulationKind::kVelocityDamper:
    case FormulationKind::kVelocityDamperAuto: {
      analysis::VelocityDamperParameters damper = config.damper;
      damper.automatic_damping = config.kind == FormulationKind::kVelocityDamperAuto;
      return analysis::VelocityDamperFormulation(damper);
    }
    case FormulationKind::kViability:
      return analysis::ViabilityFormulation(config.viability);
    case FormulationKind::kExponentialCbf:
      return analysis::ExponentialCbfFormulation(config.cbf);
    case FormulationKind::kVelocityOdi:
      return analysis::VelocityOdiFormulation(config.gamma);
  }
  throw core::InvalidInput("formulation", std::to_string(static_cast<int>(config.kind)),
                           "a FormulationKind");
}

}  // namespace

std::string_view to_string(FormulationKind kind) {
  for (const auto& [k, name] : kNames) {
    if (k == kind) {
      return name;
    }
  }
  return "unknown";
}

FormulationKind parse_formulation_kind(std::string_view text, std::string_view parameter) {
  for (const auto& [kind, name] : kNames) {
    if (name == text) {
      return kind;
    }
  }
  throw core::InvalidInput(std::string(parameter), std::string(text),
                           "adaptive, damper, damper-auto, viability, cbf or velocity-odi");
}

RowFormulation::RowFormulation(const FormulationConfig& config)
    : kind_(config.kind), formulation_(make_formulation(config)) {}

analysis::RowBound RowFormulation::update(const analysis::ConstraintState& state) {
  return std::visit([&state](auto& formulation) { return formulation.update(state); },
                    formulation_);
}

void RowFormulation::reset() {
  std::visit([](auto& formulation) { formulation.reset(); }, formulation_);
}

}  // namespace odilab::controller
