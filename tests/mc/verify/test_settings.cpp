// Every setting of a verification by its path: the table reads back what it prints, each path reaches
// its option and verify() sees it, bad text is an error naming the path and the value, and the
// documentation lists every path.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "mmrel/mc/validation/default_scenario.hpp"
#include "mmrel/mc/verify/settings.hpp"
#include "mmrel/mc/verify/verify.hpp"
#include "test_support.hpp"

namespace mmrel::mc {
namespace {

TEST(Settings, EveryValueReadsBackAsPrinted) {
  const std::vector<SettingInfo> defaults = verifySettings();
  ASSERT_GE(defaults.size(), 40u);
  VerifyOptions o;
  for (const SettingInfo& s : defaults) applySetting(o, s.path, s.value);
  const std::vector<SettingInfo> again = verifySettings(o);
  ASSERT_EQ(again.size(), defaults.size());
  for (std::size_t i = 0; i < defaults.size(); ++i)
    EXPECT_EQ(again[i].value, defaults[i].value) << defaults[i].path;
  // Non-default values too: one of each type.
  applySetting(o, "rare.importance.defensive_weight", "0.30000000000000004");
  EXPECT_EQ(o.rare.importance.defensive_weight, 0.1 + 0.2);
  for (const SettingInfo& s : verifySettings(o)) {
    if (s.path == "rare.importance.defensive_weight") {
      EXPECT_EQ(s.value, "0.30000000000000004");
    }
  }
}

TEST(Settings, EachPathReachesItsOption) {
  VerifyOptions o;
  applySetting(o, "crude.samples", "1e6");  // an integral number is a count
  applySetting(o, "rare.importance.block_size", "8192");
  applySetting(o, "rare.subset.first_run.level_probability", "0.2");
  applySetting(o, "rare.subset.first_run.proposal", "modified-metropolis");
  applySetting(o, "form.compute_sorm", "false");
  applySetting(o, "ik.extra_starts", "-0");
  applySetting(o, "estimator", "is");
  applySettingAssignment(o, "crude.target=R2'");
  applySettingAssignment(o, "analysis.model.qmc_points=65536");
  EXPECT_EQ(o.crude.samples, 1'000'000u);
  EXPECT_EQ(o.rare.importance.block_size, 8192u);
  EXPECT_EQ(o.rare.subset.first_run.level_probability, 0.2);
  EXPECT_EQ(o.rare.subset.first_run.proposal, SubsetProposal::kModifiedMetropolis);
  EXPECT_FALSE(o.form.compute_sorm);
  EXPECT_EQ(o.ik.extra_starts, 0);
  EXPECT_EQ(o.estimator, Estimator::kImportanceSampling);
  EXPECT_EQ(o.crude.target, "R2'");
  EXPECT_EQ(o.analysis.model.qmc_points, 65536u);
}

TEST(Settings, VerifyRunsWithThem) {
  VerifyOptions o;
  o.analytic_only = true;
  const VerificationReport plain = verify(defaultScenario(), o);
  applySetting(o, "form.max_design_points", "1");
  applySetting(o, "form.compute_sorm", "false");
  const VerificationReport one = verify(defaultScenario(), o);
  ASSERT_EQ(one.forms.size(), plain.forms.size());
  std::size_t more = 0;
  for (std::size_t i = 0; i < one.forms.size(); ++i) {
    EXPECT_LE(one.forms[i].form.form.design_points.size(), 1u) << i;
    more += plain.forms[i].form.form.design_points.size() > 1;
    EXPECT_TRUE(std::isnan(one.forms[i].form.form.sorm_multi_breitung)) << i;
  }
  EXPECT_GT(more, 0u);  // the default finds several design points of some component
}

TEST(Settings, BadTextNamesThePathAndTheValue) {
  VerifyOptions o;
  test::expectInputError([&] { applySetting(o, "rare.importance.block_size", "1.5"); },
                         {"rare.importance.block_size: expected a count", "got 1.5"});
  test::expectInputError([&] { applySetting(o, "crude.samples", "-5"); }, {"crude.samples", "-5"});
  test::expectInputError([&] { applySetting(o, "confidence", "nan"); },
                         {"confidence: expected a finite number"});
  test::expectInputError([&] { applySetting(o, "form.compute_sorm", "yes"); }, {"true or false", "yes"});
  test::expectInputError([&] { applySetting(o, "task.estimator", "fast"); },
                         {"task.estimator: expected crude, is, subset or auto, got fast"});
  test::expectInputError([&] { applySetting(o, "rare.block_size", "1"); },
                         {"rare.block_size: no such setting", "rare.importance.block_size", "ik.damping_mm"});
  test::expectInputError([&] { applySettingAssignment(o, "estimator"); }, {"estimator: expected PATH=VALUE"});
  // Values of the right type that break an option's constraint are its validationError()'s to name.
  applySetting(o, "rare.importance.defensive_weight", "2");
  ASSERT_TRUE(o.validationError());
  EXPECT_EQ(o.validationError()->field, "rare.importance.defensive_weight");
}

TEST(Settings, TheDocumentationListsEveryPath) {
  std::ifstream in(std::string(MMREL_SOURCE_DIR) + "/docs/cli.md");
  std::stringstream text;
  text << in.rdbuf();
  for (const SettingInfo& s : verifySettings())
    EXPECT_NE(text.str().find("| `" + s.path + "` |"), std::string::npos) << s.path;
}

}  // namespace
}  // namespace mmrel::mc
