#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "mmrel/core/bounds/bound_methods.hpp"
#include "mmrel/core/bounds/system_bounds.hpp"
#include "scenario_json.hpp"

// Hostile-input regressions (issue "Hardening"): each failed, crashed or hung before its fix.
namespace mmrel {
namespace {

using nlohmann::json;
using test::inputErrorOf;
using test::paperScenarioJson;
using test::scenarioFrom;

TEST(BoundMethods, RefuseMoreComponentsThanTheLimit) {
  const Eigen::Index m = kMaxBoundsComponents + 1;
  const std::string error = inputErrorOf([&] {
    computeBounds(Eigen::VectorXd::Constant(m, 3.0), commonCorrelation(static_cast<int>(m), 0.5), {});
  });
  EXPECT_NE(error.find("2001 components"), std::string::npos) << error;
  EXPECT_NE(error.find("the limit is 2000"), std::string::npos) << error;
}

}  // namespace
}  // namespace mmrel
