// The model registry (src/models/registry.cc).
#include "fitbench/models/registry.h"

#include <cmath>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <ceres/cost_function.h>
#include <gtest/gtest.h>

#include "fitbench/models/decay.h"
#include "fitbench/models/effects/decay_drift.h"

namespace fitbench::models {
namespace {

TEST(Registry, FindsEveryBuiltInModelByName) {
  const Registry& r = Registry::instance();
  const Model* drag = r.find("drag");
  ASSERT_NE(drag, nullptr);
  EXPECT_EQ(drag->spec.name, "drag");
  const Model* decay = r.find("decay");
  ASSERT_NE(decay, nullptr);
  EXPECT_EQ(decay->spec.name, "decay");
}

TEST(Registry, UnknownNamesAreNotFound) {
  const Registry& r = Registry::instance();
  EXPECT_EQ(r.find("nope"), nullptr);
  EXPECT_EQ(r.find(""), nullptr);
  EXPECT_EQ(r.find("Drag"), nullptr);   // case-sensitive
  EXPECT_EQ(r.find("drag "), nullptr);  // no trimming
  EXPECT_EQ(r.find("dra"), nullptr);    // no prefix matching
}

TEST(Registry, NamesInRegistrationOrder) {
  EXPECT_EQ(Registry::instance().names(), "drag, decay, tail_sine, link_harmonics, cam_joint, ipmc, ipmc_fin, swimmer");
}

TEST(Registry, InstanceIsOneSharedRegistry) {
  const Registry& a = Registry::instance();
  const Registry& b = Registry::instance();
  EXPECT_EQ(&a, &b);
  ASSERT_EQ(a.all().size(), 8u);
  EXPECT_EQ(a.all()[0].spec.name, "drag");
  EXPECT_EQ(a.all()[1].spec.name, "decay");
  // find() returns the registry's own entries, not copies.
  EXPECT_EQ(a.find("drag"), &a.all()[0]);
  EXPECT_EQ(a.find("decay"), &a.all()[1]);
}

TEST(Registry, NamesAreUniqueAndAgreeWithNamesString) {
  const Registry& r = Registry::instance();
  std::set<std::string> unique;
  std::string joined;
  for (const Model& m : r.all()) {
    EXPECT_TRUE(unique.insert(m.spec.name).second) << "duplicate model name " << m.spec.name;
    joined += (joined.empty() ? "" : ", ") + m.spec.name;
  }
  EXPECT_EQ(r.names(), joined);
}

TEST(Registry, EveryModelsCostFunctionMatchesItsSpec) {
  for (const Model& m : Registry::instance().all()) {
    SCOPED_TRACE(m.spec.name);
    ASSERT_TRUE(static_cast<bool>(m.make_cost));
    ASSERT_FALSE(m.spec.parameters.empty());
    // One row of the model's example configuration.
    Observations d;
    d.constants = m.spec.example.constants;
    for (const auto& v : m.spec.inputs) {  // a model with several inputs lists its example points
      d.variables[v.name] = {m.spec.example.rows.empty() ? m.spec.example.input_min : m.spec.example.rows.at(v.name).front()};
    }
    d.variables[m.spec.output.name] = {1.0};  // a positive placeholder: valid on logarithmic channels too
    if (!m.spec.channels.empty()) d.variables[m.spec.channel_variable] = {1.0};
    std::unique_ptr<ceres::CostFunction> cost(m.make_cost(d, 0));
    ASSERT_NE(cost, nullptr);
    EXPECT_EQ(cost->num_residuals(), 1);
    ASSERT_EQ(cost->parameter_block_sizes().size(), 1u);  // all parameters in ONE block
    EXPECT_EQ(static_cast<std::size_t>(cost->parameter_block_sizes()[0]), m.spec.parameters.size());
    EXPECT_EQ(m.num_parameters(), m.spec.parameters.size());
    EXPECT_EQ(m.spec.example.parameters.size(), m.spec.parameters.size());
    // The example parameters give a finite prediction.
    EXPECT_TRUE(std::isfinite(m.predict(d, 0, m.spec.example.parameters)));
  }
}


// --- registration rules: checked in every build (a broken rule throws std::logic_error) ----------

namespace bad {
struct DriftNamedLikeTheBase : DecayDrift {
  static EffectSpec spec() {
    EffectSpec s = DecayDrift::spec();
    s.parameters[0].name = "zeta";
    return s;
  }
};
struct SecondDriftSameParameter : DecayDrift {
  static EffectSpec spec() {
    EffectSpec s = DecayDrift::spec();
    s.name = "drift2";
    return s;
  }
};
struct DriftWithoutExample : DecayDrift {
  static EffectSpec spec() {
    EffectSpec s = DecayDrift::spec();
    s.name = "drift3";
    s.parameters[0].name = "d3";
    s.example.clear();
    return s;
  }
};
struct DriftCountingTwo : DecayDrift {
  static constexpr int kNumParameters = 2;
  static EffectSpec spec() {
    EffectSpec s = DecayDrift::spec();
    s.name = "drift4";
    s.parameters[0].name = "d4";
    return s;
  }
};
}  // namespace bad

template <typename F>
std::string registration_error(F&& register_it) {
  Registry r;
  try {
    register_it(r);
  } catch (const std::logic_error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(RegistryRules, ABrokenRegistrationThrowsNamingTheRuleAndTheRemedy) {
  EXPECT_EQ(registration_error([](Registry& r) { r.add_effect<DecayDrift>(); }),
            "fitbench registry: effect decay.drift: its model decay is not registered (register the model before its "
            "effects)");
  EXPECT_EQ(registration_error([](Registry& r) {
              r.add<Decay>();
              r.add<Decay>();
            }),
            "fitbench registry: model decay is registered twice (give each model its own name)");
  EXPECT_EQ(registration_error([](Registry& r) {
              r.add<Decay>();
              r.add_effect<DecayDrift>();
              r.add_effect<DecayDrift>();
            }),
            "fitbench registry: effect decay.drift is registered twice (give each effect of a model its own name)");
  EXPECT_EQ(registration_error([](Registry& r) {
              r.add<Decay>();
              r.add_effect<bad::DriftNamedLikeTheBase>();
            }),
            "fitbench registry: effect decay.drift: its parameter zeta is named like a parameter of decay (a composed "
            "model needs distinct names: rename it)");
  EXPECT_EQ(registration_error([](Registry& r) {
              r.add<Decay>();
              r.add_effect<DecayDrift>();
              r.add_effect<bad::SecondDriftSameParameter>();
            }),
            "fitbench registry: effects decay.drift2 and decay.drift share the parameter name d (they may be composed "
            "together: rename one)");
  EXPECT_EQ(registration_error([](Registry& r) {
              r.add<Decay>();
              r.add_effect<bad::DriftWithoutExample>();
            }),
            "fitbench registry: effect decay.drift3: its example has 0 values for 1 parameters (give one value per "
            "parameter)");
  EXPECT_EQ(registration_error([](Registry& r) {
              r.add<Decay>();
              r.add_effect<bad::DriftCountingTwo>();
            }),
            "fitbench registry: effect decay.drift4: kNumParameters = 2 but spec() lists 1 parameters (make them "
            "agree)");
  // The built-in registry keeps every rule.
  EXPECT_EQ(registration_error([](Registry&) { (void)Registry::instance(); }), "(no error)");
}

}  // namespace
}  // namespace fitbench::models
