// The tolerance-scale design question (mc/design.hpp): the scale it returns meets the target on the
// first-order model, and bad input is an error naming the option.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "mmrel/core/analysis/system_reliability.hpp"
#include "mmrel/core/base/error.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/mc/verify/design.hpp"
#include "paper_fixture.hpp"

namespace mmrel::mc {
namespace {

double linearExactOf(const Scenario& s, const std::string& arm) {
  const SystemReliability r = analyzeSystemReliability(s, computeSystemGeometry(s));
  for (const ComponentReliability& c : r.find(SystemKind::kSeries)->components)
    if (s.armName(c.component.id) == arm) return c.reliability.linear_exact.pf;
  return NAN;
}

TEST(Design, TheLinearExactPfAtTheReturnedScaleEqualsTheTarget) {
  const Scenario& paper = test::paperScenario();
  for (const auto& [target, scope] :
       {std::pair{1e-3, ToleranceScope::kAll}, std::pair{1e-9, ToleranceScope::kAll}}) {
    DesignOptions o;
    o.target_pf = target;
    o.figure = "R1";
    o.scope = scope;
    o.verify = false;
    const DesignResult d = designToleranceScale(paper, o);
    // Recomputed independently from the scaled scenario: the target to 1e-6 relative.
    EXPECT_NEAR(linearExactOf(withScaledTolerances(paper, d.scale, scope), "R1") / target, 1.0, 1e-6);
    EXPECT_NEAR(d.pf_linear_exact / target, 1.0, 1e-6);
    // The largest such scale: a little more exceeds the target.
    EXPECT_GT(linearExactOf(withScaledTolerances(paper, d.scale * (1 + 1e-4), scope), "R1"), target);
    EXPECT_FALSE(d.mc.has_value());
  }
}

TEST(Design, ASystemFigureUsesTheModelsTightestUpperBound) {
  DesignOptions o;
  o.target_pf = 1e-6;
  o.figure = "series";
  o.scope = ToleranceScope::kAll;
  o.verify = false;
  const DesignResult d = designToleranceScale(test::paperScenario(), o);
  EXPECT_NEAR(d.pf_linear_exact / 1e-6, 1.0, 1e-6);
  const Scenario scaled = withScaledTolerances(test::paperScenario(), d.scale, o.scope);
  const SystemReliability r = analyzeSystemReliability(scaled, computeSystemGeometry(scaled));
  double upper = 1.0;
  for (const NamedInterval& n : r.find(SystemKind::kSeries)->model.methods)
    upper = std::min(upper, n.interval.upper);
  EXPECT_NEAR(upper / 1e-6, 1.0, 1e-6);
  EXPECT_GT(d.scale, 0.0);
  EXPECT_LT(d.scale, 1.0);
}

TEST(Design, BadInputIsAnErrorNamingIt) {
  auto message = [](DesignOptions o) -> std::string {
    o.verify = false;
    try {
      designToleranceScale(test::paperScenario(), o);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  DesignOptions o;
  o.target_pf = 0.0;
  EXPECT_NE(message(o).find("target_pf"), std::string::npos);
  o.target_pf = 1e-3;
  o.figure = "R9";
  EXPECT_NE(message(o).find("\"R9\""), std::string::npos);
  o.figure = "series";
  o.target_pf = 1e-6;  // the link sigmas alone already exceed it
  o.scope = ToleranceScope::kClearances;
  EXPECT_NE(message(o).find("out of reach"), std::string::npos);
  // Issue 33: a target far out of reach names the probability reached, not inf.
  o.target_pf = 1e-29;
  EXPECT_NE(message(o).find("out of reach"), std::string::npos);
  EXPECT_EQ(message(o).find("inf"), std::string::npos) << message(o);
  // Issue 33: 1e-300 of every sigma ran for minutes and ended in "sigma.a[0]: ... got -nan".
  o.scope = ToleranceScope::kAll;
  for (double target : {1e-300, 5e-324}) {
    o.target_pf = target;
    const std::string m = message(o);
    EXPECT_NE(m.find("target_pf: must lie in [1e-30, 1)"), std::string::npos) << m;
    EXPECT_EQ(m.find("nan"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace mmrel::mc
