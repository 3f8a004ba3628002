#include "cotrans/model/mismatch.hpp"

#include <gtest/gtest.h>

#include "../team_fixtures.hpp"

namespace cotrans {
namespace {

// the factors every body got: plant mass / model mass and plant inertia / model inertia
std::vector<std::pair<double, double>> factors(const TeamModel& model, const TeamModel& plant) {
  std::vector<std::pair<double, double>> f;
  for (std::size_t i = 0; i < model.robots.size(); ++i)
    for (std::size_t k = 0; k < model.robots[i].links.size(); ++k) {
      const Link& a = model.robots[i].links[k];
      const Link& b = plant.robots[i].links[k];
      if (a.mass == 0.0) {
        EXPECT_EQ(b.mass, 0.0);
        continue;
      }
      EXPECT_EQ(a.com, b.com);
      f.emplace_back(b.mass / a.mass, b.inertia(0, 0) / a.inertia(0, 0));
      EXPECT_LT((b.inertia - f.back().second * a.inertia).norm(), 1e-15);
    }
  f.emplace_back(plant.object.mass / model.object.mass,
                 plant.object.inertia(0, 0) / model.object.inertia(0, 0));
  return f;
}

TEST(Mismatch, ScalesEveryBodyWithMassAndNothingElse) {
  const TeamModel team = test::paperTeam().team;
  ModelMismatch mm;
  mm.mass_scale = 1.2;
  mm.inertia_scale = 0.8;
  const TeamModel plant = mismatchedTeam(team, mm);
  const auto f = factors(team, plant);
  ASSERT_EQ(f.size(), 3u * 3u + 1u);  // base, link1, link2 of three agents, and the object
  for (const auto& [fm, fi] : f) {
    EXPECT_NEAR(fm, 1.2, 1e-15);
    EXPECT_NEAR(fi, 0.8, 1e-15);
  }
  for (std::size_t i = 0; i < team.robots.size(); ++i)
    for (std::size_t k = 0; k < team.robots[i].joints.size(); ++k)
      EXPECT_EQ(team.robots[i].joints[k].origin.p, plant.robots[i].joints[k].origin.p);
  plant.validate();
}

TEST(Mismatch, SeededRangeIsReproduciblePerSeedAndStaysInsideIt) {
  const TeamModel team = test::paperTeam().team;
  ModelMismatch mm;
  mm.range = 0.2;
  mm.seed = 11;
  const auto a = factors(team, mismatchedTeam(team, mm));
  const auto b = factors(team, mismatchedTeam(team, mm));
  EXPECT_EQ(a, b);  // same seed, same plant
  mm.seed = 12;
  const auto c = factors(team, mismatchedTeam(team, mm));
  EXPECT_NE(a, c);  // another seed, another plant
  double lo = 2.0, hi = 0.0;
  for (const auto& [fm, fi] : a) {
    for (double v : {fm, fi}) {
      EXPECT_GE(v, 0.8);
      EXPECT_LE(v, 1.2);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  EXPECT_LT(lo, 0.95);  // 20 draws spread over the range, not all at 1
  EXPECT_GT(hi, 1.05);
}

TEST(Mismatch, RejectsNonPositiveScalesAndRangesOutsideZeroToOne) {
  const TeamModel team = test::paperTeam().team;
  ModelMismatch mm;
  mm.mass_scale = 0.0;
  EXPECT_THROW(mismatchedTeam(team, mm), std::invalid_argument);
  mm = {};
  mm.range = 1.0;
  EXPECT_THROW(mismatchedTeam(team, mm), std::invalid_argument);
  mm = {};
  EXPECT_FALSE(mm.active());
}

}  // namespace
}  // namespace cotrans
