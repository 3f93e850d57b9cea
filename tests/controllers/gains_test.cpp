// The one gain list (formtune/controllers/gains.hpp): for_each_gain visits every
// numeric member of GainsT exactly once, in the declared order, and the names,
// sizes, lookups, cascade use and validation derived from it agree with the
// members themselves.
#include <gtest/gtest.h>

#include <ceres/jet.h>
#include <set>
#include <string>

#include "formtune/controllers/gains.hpp"

namespace formtune {
namespace {

TEST(GainsTest, TheFieldListCoversEveryNumericMemberOnceInOrder) {
  // The visited members tile the struct from its start up to switch_function:
  // a vector member added to GainsT but not to for_each_gain leaves a gap.
  Gains g;
  const char* next = reinterpret_cast<const char*>(&g);
  int visited = 0;
  for_each_gain(g, [&](const GainInfo& info, const auto& member) {
    EXPECT_EQ(reinterpret_cast<const char*>(&member), next) << info.name;
    EXPECT_EQ(member.size(), info.size_for(kTriangle)) << info.name;
    next = reinterpret_cast<const char*>(&member) + sizeof(member);
    ++visited;
  });
  EXPECT_EQ(next, reinterpret_cast<const char*>(&g.switch_function));
  EXPECT_EQ(visited, static_cast<int>(kGainInfo.size()));
}

TEST(GainsTest, TheTableLookupsAndUsersFollowTheFieldList) {
  std::set<std::string_view> names;
  Gains g;
  int index = 0;
  for_each_gain(g, [&](const GainInfo& info, auto& member) {
    EXPECT_EQ(kGainInfo[index].name, info.name);
    EXPECT_EQ(gain_info(info.name), &kGainInfo[index]);
    EXPECT_TRUE(names.insert(info.name).second) << info.name << " listed twice";
    const GainRef ref = gain_by_name(g, info.name);
    EXPECT_EQ(ref.data, member.data()) << info.name;
    EXPECT_EQ(ref.size, info.size_for(kTriangle)) << info.name;
    ++index;
  });
  EXPECT_EQ(gain_info("switch"), nullptr);
  EXPECT_EQ(gain_by_name(g, "k2").data, nullptr);
  // docs/model.md §4.6: which law reads which gain.
  const CascadeKind pd{OuterLaw::kPd, InnerLaw::kNone}, smc_di{OuterLaw::kSmc, InnerLaw::kDi},
      pd_smcv{OuterLaw::kPd, InnerLaw::kSmcv};
  EXPECT_TRUE(cascade_uses_gain(pd, "k1"));
  EXPECT_FALSE(cascade_uses_gain(pd, "QD"));
  EXPECT_FALSE(cascade_uses_gain(smc_di, "k1"));
  EXPECT_TRUE(cascade_uses_gain(smc_di, "boundary_F"));
  EXPECT_TRUE(cascade_uses_gain(smc_di, "QD"));
  EXPECT_FALSE(cascade_uses_gain(smc_di, "kV"));
  EXPECT_TRUE(cascade_uses_gain(pd_smcv, "switch_width"));
  EXPECT_FALSE(cascade_uses_gain(pd_smcv, "switch"));
}

TEST(GainsTest, DefaultsAreThePapersOnEveryScalar) {
  // Section 4 of the paper, docs/model.md §4.6; the Jet gains (the gradient's)
  // start from the same values with zero derivative parts.
  const Gains g;
  EXPECT_EQ(g.k1, (Vec6() << 1, 1, 2, 5, 1, 1).finished());
  EXPECT_EQ(g.delta_c, Vec6::Constant(0.6));
  EXPECT_EQ(g.boundary_F, Vec6::Constant(0.5));
  EXPECT_EQ(g.QD, Vec2::Constant(7.0));
  EXPECT_EQ(g.kV, Vec2::Constant(1.5));
  EXPECT_EQ(g.switch_width, Vec2::Constant(0.05));
  using Jet = ceres::Jet<double, 2>;
  const GainsT<Jet> jets;
  for_each_gain(jets, [&](const GainInfo& info, const auto& member) {
    const double* value = gain_by_name(g, info.name);
    for (int k = 0; k < info.size_for(kTriangle); ++k) {
      EXPECT_EQ(member(k).a, value[k]) << info.name << "[" << k << "]";
      EXPECT_TRUE(member(k).v.isZero()) << info.name;
    }
  });
}

TEST(GainsTest, ValidationNamesTheFirstBadGainAndIndex) {
  EXPECT_EQ(validate_gains(Gains{}), "");
  for (const GainInfo& info : kGainInfo) {
    Gains g;
    const int size = info.size_for(kTriangle);
    gain_by_name(g, info.name).data[size - 1] = 0.0;
    const std::string expected = std::string(info.name) + ": expected every value > 0, got 0" +
                                 (size > 1 ? " at index " + std::to_string(size - 1) : "");
    EXPECT_EQ(validate_gains(g), expected);
  }
}

TEST(GainsTest, VirtualStructureDefaultsHoldOneValuePerVariable) {
  // docs/model.md §4.6: 2N values per formation gain, k1 = 1 on the shape
  // variables and the paper's 5, 1, 1 on xc, yc, theta; the inner gains the paper's.
  for (const int robots : {2, 5, 128}) {
    const Gains g = virtual_structure_gains(robots);
    const int n = 2 * robots;
    EXPECT_EQ(g.formation_size(), n);
    EXPECT_EQ(formation_gain_size_problem(g, n), "");
    FormationVec k1 = FormationVec::Ones(n);
    k1(n - 3) = 5.0;
    EXPECT_EQ(g.k1, k1);
    EXPECT_EQ(g.delta_c, FormationVec::Constant(n, 0.6));
    EXPECT_EQ(g.boundary_F, FormationVec::Constant(n, 0.5));
    EXPECT_EQ(g.QD, Gains{}.QD);
    EXPECT_EQ(validate_gains(g), "");
  }
  EXPECT_EQ(formation_gain_size_problem(virtual_structure_gains(2), 10),
            "k1: expected 10 values (2N = 10 for 5 robots), got 4");
}

}  // namespace
}  // namespace formtune
