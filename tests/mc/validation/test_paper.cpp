#include <gtest/gtest.h>

#include "mmrel/mc/validation/paper.hpp"

namespace mmrel {
namespace {

TEST(Paper, EveryReproducibleValueMatches) {
  const std::vector<PaperValue> values = paperValues();
  int reproducible = 0, misprints = 0;
  for (const PaperValue& v : values) {
    if (v.reproducible) {
      ++reproducible;
      EXPECT_TRUE(v.matches) << v.section << " " << v.quantity << ": printed " << v.printed << ", mmrel "
                             << v.computed << " (" << v.tolerance << ")";
    } else {
      ++misprints;
      EXPECT_FALSE(v.reason.empty()) << v.quantity;
    }
  }
  EXPECT_GT(reproducible, 50);
  EXPECT_GE(misprints, 8);
  EXPECT_TRUE(allReproducibleMatch(values));
}

TEST(Paper, MisprintsAreReallyOff) {
  for (const PaperValue& v : paperValues()) {
    if (v.reproducible) continue;
    if (v.quantity.find("position miss") != std::string::npos) {
      EXPECT_GT(v.computed, 10.0) << v.quantity;  // hundreds of mm, docs/reproduction.md
    } else {
      EXPECT_GT(v.relative_difference, 1e-4) << v.quantity;
    }
  }
}

}  // namespace
}  // namespace mmrel
