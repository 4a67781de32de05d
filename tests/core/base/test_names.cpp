// Every closed set's name table: each value once, each name once, the values 0 .. n-1 of the enum, and
// every name reads back as its value.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "mmrel/core/base/names.hpp"
#include "mmrel/core/bounds/bound_methods.hpp"
#include "mmrel/core/first_order/joint_exceedance.hpp"
#include "mmrel/core/kinematics/calibration.hpp"
#include "mmrel/core/kinematics/ik.hpp"
#include "mmrel/core/kinematics/trajectory.hpp"
#include "mmrel/core/model/scenario.hpp"
#include "mmrel/mc/engine/system.hpp"
#include "mmrel/mc/estimators/estimate.hpp"
#include "mmrel/mc/estimators/subset_simulation.hpp"
#include "mmrel/mc/verify/design.hpp"
#include "mmrel/mc/verify/verify.hpp"

namespace mmrel {
namespace {

template <NamedEnum E>
void expectCompleteTable(const char* enum_name) {
  std::set<int> values;
  std::set<std::string> names;
  for (const Named<E>& n : nameTable(E{})) {
    EXPECT_TRUE(values.insert(static_cast<int>(n.value)).second) << enum_name << ": a value twice";
    EXPECT_TRUE(names.insert(n.name).second) << enum_name << ": the name " << n.name << " twice";
    EXPECT_EQ(parseName<E>(n.name), n.value) << enum_name << " " << n.name;
    EXPECT_STREQ(toString(n.value), n.name);
  }
  // The enumerators are numbered from 0 without gaps: the table covers all of them.
  EXPECT_EQ(*values.begin(), 0) << enum_name;
  EXPECT_EQ(*values.rbegin(), static_cast<int>(values.size()) - 1) << enum_name;
  EXPECT_FALSE(parseName<E>("no such name")) << enum_name;
  EXPECT_EQ(namesOf<E>().size(), values.size()) << enum_name;
}

TEST(Names, EveryTableNamesEveryValueOnce) {
  expectCompleteTable<BoundMethod>("BoundMethod");
  expectCompleteTable<BoundsMethods>("BoundsMethods");
  expectCompleteTable<TrajectoryProfile>("TrajectoryProfile");
  expectCompleteTable<ClearanceInTime>("ClearanceInTime");
  expectCompleteTable<IkMethod>("IkMethod");
  expectCompleteTable<JointExceedanceStatus>("JointExceedanceStatus");
  expectCompleteTable<JointExceedanceMethod>("JointExceedanceMethod");
  expectCompleteTable<CalibrationMethod>("CalibrationMethod");
  expectCompleteTable<CorrelationSpec::Kind>("CorrelationSpec::Kind");
  expectCompleteTable<SystemKind>("SystemKind");
  expectCompleteTable<TaskScope>("TaskScope");
  expectCompleteTable<ComponentRole>("ComponentRole");
  expectCompleteTable<mc::Estimator>("Estimator");
  expectCompleteTable<mc::StopReason>("StopReason");
  expectCompleteTable<mc::Verdict>("Verdict");
  expectCompleteTable<mc::SubsetProposal>("SubsetProposal");
  expectCompleteTable<mc::ToleranceScope>("ToleranceScope");
  expectCompleteTable<mc::CheckBasis>("CheckBasis");
  expectCompleteTable<mc::CheckMethod>("CheckMethod");
}

TEST(Names, ListsForMessagesAndChoices) {
  EXPECT_EQ(nameList<mc::Estimator>(), "crude, is, subset or auto");
  EXPECT_EQ(nameList({mc::Estimator::kSubsetSimulation}), "crude, is or auto");
  EXPECT_EQ(quotedNameList<ClearanceInTime>(), "\"fixed\", \"independent\" or \"correlated\"");
  EXPECT_EQ(namesOf({CalibrationMethod::kGiven}),
            (std::vector<std::string>{"two-point", "least-squares", "umeyama"}));
}

}  // namespace
}  // namespace mmrel
