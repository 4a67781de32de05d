// computeBounds, what `mmrel bounds` computes: its limits.
#include <gtest/gtest.h>

#include <string>

#include "mmrel/core/bounds/bound_methods.hpp"
#include "mmrel/core/bounds/system_bounds.hpp"
#include "scenario_json.hpp"

namespace mmrel {
namespace {

using test::inputErrorOf;

// A hardening regression: past the limit, an error instead of minutes of work.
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
