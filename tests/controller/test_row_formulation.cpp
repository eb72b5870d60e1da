// RowFormulation against the analysis formulations used directly on the same states (a second
// path), and the checks that a formulation fits its rows.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "controller_support.hpp"
#include "odilab/analysis/formulations.hpp"
#include "odilab/controller/row_formulation.hpp"
#include "odilab/controller/task_space_controller.hpp"

namespace odilab::controller {
namespace {

using test::parameter_of;

FormulationConfig config_of(FormulationKind kind) {
  FormulationConfig config;
  config.kind = kind;
  config.adaptive.xi = 1.2;
  config.adaptive.h_d = 0.05;
  config.adaptive.phi_p = 2.0;
  config.adaptive.phi_v = 1.0;
  config.damper.dt = 0.005;
  config.damper.alpha = 2.0;
  config.damper.h_i = 0.05;
  config.damper.offset = 0.01;
  config.viability.dt = 0.005;
  config.viability.a_max = 0.0;  // estimated at activation
  config.viability.h_d = 0.05;
  config.cbf.p1 = 5.0;
  config.cbf.p2 = 8.0;
  config.cbf.h_d = 0.05;
  config.gamma = 7.0;
  return config;
}

/// A margin that enters the activation band, crosses zero, and leaves again (twice), with a
/// moving bound: every activation path of every formulation is visited.
std::vector<analysis::ConstraintState> states() {
  std::vector<analysis::ConstraintState> out;
  for (int k = 0; k < 400; ++k) {
    const double t = 0.005 * k;
    analysis::ConstraintState s;
    s.t = t;
    s.h = 0.03 + 0.08 * std::cos(3.0 * t) - 0.002 * k / 40.0;
    s.bound_rate = 0.01 * std::sin(t);
    s.hd = -0.24 * std::sin(3.0 * t) + s.bound_rate;
    out.push_back(s);
  }
  return out;
}

void expect_same(const analysis::RowBound& a, const analysis::RowBound& b, int k) {
  EXPECT_EQ(a.active, b.active) << "tick " << k;
  EXPECT_EQ(a.activated, b.activated) << "tick " << k;
  EXPECT_EQ(a.hdd_min, b.hdd_min) << "tick " << k;
  EXPECT_EQ(a.kp, b.kp) << "tick " << k;
  EXPECT_EQ(a.kv, b.kv) << "tick " << k;
}

/// Runs `row` and `direct` on the same states (with a reset half way) and compares the rows.
template <typename Direct>
void expect_same_rows(RowFormulation row, Direct direct) {
  const std::vector<analysis::ConstraintState> sequence = states();
  int activations = 0, active = 0;
  for (std::size_t k = 0; k < sequence.size(); ++k) {
    if (k == sequence.size() / 2) {
      row.reset();
      direct.reset();
    }
    const analysis::RowBound a = row.update(sequence[k]);
    const analysis::RowBound b = direct.update(sequence[k]);
    expect_same(a, b, static_cast<int>(k));
    activations += a.activated ? 1 : 0;
    active += a.active ? 1 : 0;
  }
  EXPECT_GE(activations, 2);  // the sequence does exercise the activation memory
  EXPECT_GT(active, 0);
}

TEST(RowFormulation, AdaptiveOdiGivesTheAnalysisRow) {
  const FormulationConfig c = config_of(FormulationKind::kAdaptiveOdi);
  expect_same_rows(RowFormulation(c), analysis::AdaptiveOdiFormulation(c.adaptive));
}

TEST(RowFormulation, FixedDamperIgnoresTheAutomaticFlagOfTheConfig) {
  FormulationConfig c = config_of(FormulationKind::kVelocityDamper);
  c.damper.automatic_damping = true;  // the kind decides
  analysis::VelocityDamperParameters p = c.damper;
  p.automatic_damping = false;
  expect_same_rows(RowFormulation(c), analysis::VelocityDamperFormulation(p));
}

TEST(RowFormulation, AutomaticDamperSetsTheAutomaticFlag) {
  FormulationConfig c = config_of(FormulationKind::kVelocityDamperAuto);
  c.damper.automatic_damping = false;  // the kind decides
  analysis::VelocityDamperParameters p = c.damper;
  p.automatic_damping = true;
  expect_same_rows(RowFormulation(c), analysis::VelocityDamperFormulation(p));
}

TEST(RowFormulation, ViabilityGivesTheAnalysisRow) {
  const FormulationConfig c = config_of(FormulationKind::kViability);
  expect_same_rows(RowFormulation(c), analysis::ViabilityFormulation(c.viability));
}

TEST(RowFormulation, ExponentialCbfGivesTheAnalysisRow) {
  const FormulationConfig c = config_of(FormulationKind::kExponentialCbf);
  expect_same_rows(RowFormulation(c), analysis::ExponentialCbfFormulation(c.cbf));
}

TEST(RowFormulation, VelocityOdiGivesTheAnalysisRow) {
  const FormulationConfig c = config_of(FormulationKind::kVelocityOdi);
  expect_same_rows(RowFormulation(c), analysis::VelocityOdiFormulation(c.gamma));
  EXPECT_TRUE(RowFormulation(c).is_velocity());
  EXPECT_FALSE(RowFormulation(config_of(FormulationKind::kAdaptiveOdi)).is_velocity());
}

TEST(RowFormulation, NamesRoundTripAndUnknownNamesAreRejected) {
  for (const FormulationKind kind :
       {FormulationKind::kAdaptiveOdi, FormulationKind::kVelocityDamper,
        FormulationKind::kVelocityDamperAuto, FormulationKind::kViability,
        FormulationKind::kExponentialCbf, FormulationKind::kVelocityOdi}) {
    EXPECT_EQ(parse_formulation_kind(to_string(kind)), kind);
    EXPECT_EQ(RowFormulation(config_of(kind)).kind(), kind);
  }
  EXPECT_EQ(to_string(FormulationKind::kVelocityDamperAuto), "damper-auto");
  EXPECT_EQ(parameter_of([] { parse_formulation_kind("odi"); }), "formulation");
  EXPECT_EQ(parameter_of([] { parse_formulation_kind("Adaptive", "--formulation"); }),
            "--formulation");
}

TEST(RowFormulation, ParametersAreValidatedByTheAnalysisFormulation) {
  FormulationConfig c = config_of(FormulationKind::kAdaptiveOdi);
  c.adaptive.xi = 0.5;
  EXPECT_EQ(parameter_of([&] { RowFormulation{c}; }), "xi");
  c = config_of(FormulationKind::kVelocityDamperAuto);
  c.damper.h_i = std::numeric_limits<double>::infinity();  // automatic damping needs finite h_i
  EXPECT_EQ(parameter_of([&] { RowFormulation{c}; }), "h_i");
  c = config_of(FormulationKind::kVelocityOdi);
  c.gamma = 0.0;
  EXPECT_EQ(parameter_of([&] { RowFormulation{c}; }), "gamma");
}

TEST(RowFormulation, KindMustFitTheConstraintRows) {
  plants::SimbodyRobotModel model(test::arm7_tree());
  TaskSpaceController controller(model, ControllerSettings{});
  auto rows = [&](RowKind kind) {
    return std::make_unique<test::JointRows>(
        model, std::vector<test::JointRows::Row>{{0, 1.0, constant_bound(-1.0)}}, kind);
  };
  EXPECT_EQ(parameter_of([&] {
              controller.add_constraint(rows(RowKind::kPosition),
                                        config_of(FormulationKind::kVelocityOdi));
            }),
            "formulation");
  for (const FormulationKind kind :
       {FormulationKind::kAdaptiveOdi, FormulationKind::kVelocityDamper,
        FormulationKind::kVelocityDamperAuto, FormulationKind::kViability,
        FormulationKind::kExponentialCbf}) {
    EXPECT_EQ(
        parameter_of([&] { controller.add_constraint(rows(RowKind::kVelocity), config_of(kind)); }),
        "formulation")
        << to_string(kind);
    EXPECT_EQ(
        parameter_of([&] { controller.add_constraint(rows(RowKind::kPosition), config_of(kind)); }),
        "none")
        << to_string(kind);
  }
  EXPECT_EQ(parameter_of([&] {
              controller.add_constraint(rows(RowKind::kVelocity),
                                        config_of(FormulationKind::kVelocityOdi));
            }),
            "none");
  FormulationConfig bad = config_of(FormulationKind::kAdaptiveOdi);
  bad.adaptive.h_d = -1.0;
  EXPECT_EQ(parameter_of([&] { controller.add_constraint(rows(RowKind::kPosition), bad); }), "h_d");
  EXPECT_EQ(controller.constraints().size(), 6u);  // the rejected ones were not added
}

}  // namespace
}  // namespace odilab::controller
