#include "cotrans/io/scenario_generator.hpp"

#include <array>
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/model/constraints.hpp"
#include "cotrans/model/distance.hpp"
#include "cotrans/model/grasp.hpp"

namespace cotrans {
namespace {

std::string yamlOf(const ScenarioSpec& spec) {
  return scenarioToYaml(buildScenario(spec, spec.name));
}

TEST(ScenarioGenerator, UniformDrawsArePortableAndInRange) {
  // std::mt19937's sequence is fixed by the standard (its 10000th output is 4123659995), and
  // uniform01 uses only those integers: the first draw of seed 5489 is a fixed number
  std::mt19937 ref;
  for (int k = 0; k < 9999; ++k) ref();
  EXPECT_EQ(ref(), 4123659995u);
  std::mt19937 e1(5489u);
  const std::uint32_t a = 3499211612u >> 5, b = 581869302u >> 6;  // its first two outputs
  EXPECT_EQ(uniform01(e1), (a * 67108864.0 + b) / 9007199254740992.0);

  std::mt19937 e(42u);
  std::array<int, 5> hits{};
  for (int k = 0; k < 5000; ++k) {
    const double u = uniform01(e);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    const double r = uniformReal(e, -2.0, 3.0);
    ASSERT_GE(r, -2.0);
    ASSERT_LT(r, 3.0);
    const int i = uniformInt(e, 2, 6);
    ASSERT_GE(i, 2);
    ASSERT_LE(i, 6);
    ++hits[static_cast<std::size_t>(i - 2)];
  }
  for (int h : hits) EXPECT_GT(h, 800);  // about 1000 each
}

TEST(ScenarioGenerator, SameSeedGivesTheSameScenario) {
  for (std::uint32_t seed : {1u, 17u, 4000000000u}) {
    const std::string a = yamlOf(generateScenario(seed));
    const std::string b = yamlOf(generateScenario(seed));
    EXPECT_EQ(a, b) << "seed " << seed;
  }
}

// the controller is paper.yaml's with the leader's exact follower rows and det_margin 0.3
// (docs/generated-scenarios.md, "Controller"), written into the file
TEST(ScenarioGenerator, ControllerIsThePapersWithTheExactFollowerRows) {
  const ScenarioSpec paper = parseScenarioSpec(paperScenarioYaml(), "paper");
  const ScenarioSpec g = generateScenario(5);
  EXPECT_TRUE(g.controller.exact_follower_kinematics);
  EXPECT_TRUE(g.controller.bound_follower_singularity);
  EXPECT_TRUE(g.controller.bound_follower_inputs);
  EXPECT_TRUE(g.controller.bound_follower_input_rates);
  EXPECT_TRUE(g.controller.soft_follower_inputs);
  EXPECT_EQ(g.controller.det_margin, 0.3);
  EXPECT_EQ(g.controller.speed_margin, paper.controller.speed_margin);
  EXPECT_EQ(g.controller.position_margin, paper.controller.position_margin);
  EXPECT_TRUE(g.controller.carry_lower_priority_volumes);
  const std::string y = yamlOf(g);
  EXPECT_NE(y.find("exact_follower_kinematics: true"), std::string::npos);
  EXPECT_NE(y.find("det_margin: 0.3"), std::string::npos);
  EXPECT_NE(y.find("soft_follower_inputs: true"), std::string::npos);
}

TEST(ScenarioGenerator, DifferentSeedsGiveDifferentScenarios) {
  std::set<std::string> texts;
  for (std::uint32_t seed = 1; seed <= 12; ++seed) texts.insert(yamlOf(generateScenario(seed)));
  EXPECT_EQ(texts.size(), 12u);
}

TEST(ScenarioGenerator, DrawsEveryTeamSizeAndObstacleCount) {
  std::set<std::size_t> sizes, counts;
  for (std::uint32_t seed = 1; seed <= 30; ++seed) {
    const ScenarioSpec s = generateScenario(seed);
    sizes.insert(s.agents.size());
    counts.insert(s.obstacles.size());
  }
  EXPECT_EQ(sizes, (std::set<std::size_t>{2, 3, 4, 5}));
  EXPECT_EQ(counts, (std::set<std::size_t>{0, 1, 2, 3}));
}

TEST(ScenarioGenerator, OptionsFixTeamSizeAndObstacles) {
  for (int n = kGeneratorMinAgents; n <= kGeneratorMaxAgents; ++n)
    for (int k = 0; k <= kGeneratorMaxObstacles; ++k) {
      GeneratorOptions o;
      o.agents = n;
      o.obstacles = k;
      o.duration = 12.5;
      const ScenarioSpec s = generateScenario(static_cast<std::uint32_t>(10 * n + k), o);
      EXPECT_EQ(static_cast<int>(s.agents.size()), n);
      EXPECT_EQ(static_cast<int>(s.obstacles.size()), k);
      EXPECT_EQ(s.duration, 12.5);
    }
}

TEST(ScenarioGenerator, BadOptionsThrow) {
  auto bad = [](auto change) {
    GeneratorOptions o;
    change(o);
    EXPECT_THROW(generateScenario(1, o), ScenarioError);
  };
  bad([](GeneratorOptions& o) { o.agents = 1; });
  bad([](GeneratorOptions& o) { o.agents = 6; });
  bad([](GeneratorOptions& o) { o.obstacles = 4; });
  bad([](GeneratorOptions& o) { o.obstacles = -2; });
  bad([](GeneratorOptions& o) { o.duration = std::nan(""); });
  bad([](GeneratorOptions& o) { o.duration = 0.5; });
  bad([](GeneratorOptions& o) { o.max_attempts = 0; });
  bad([](GeneratorOptions& o) { o.obstacle_margin = -1.0; });
}

// the long tier's seeds: each builds, and is checked here independently of the generator's own
// check: inverse kinematics of start and goal from the joint-range midpoint inside the limits,
// away from singularities, every volume at a positive metric distance from every obstacle and
// from the other agents at both poses; the written file loads back to the same scenario
TEST(ScenarioGenerator, LongTierSeedsAreReachableAndClear) {
  for (std::uint32_t seed = 1; seed <= 30; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const ScenarioSpec spec = generateScenario(seed);
    EXPECT_EQ(spec.name, "generated-" + std::to_string(seed));
    EXPECT_EQ(checkGeneratedScenario(spec, GeneratorOptions{}), "");
    const Scenario sc = buildScenario(spec, spec.name);
    const Scenario again = loadScenarioString(scenarioToYaml(sc), "written");
    EXPECT_EQ(scenarioToYaml(again), scenarioToYaml(sc));
    const ObjectModel& obj = sc.team().object;
    for (const VecT<double>* x : {&spec.object.start, &spec.object.goal}) {
      Eigen::Vector3d p_O;
      Eigen::Matrix3d R_O;
      poseFromObjectCoordinates(obj, *x, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), p_O,
                                R_O);
      std::vector<std::vector<WorldEllipsoid<double>>> vols;
      for (std::size_t i = 0; i < sc.agents().size(); ++i) {
        const CoupledAgentModel& a = sc.agents()[i];
        RobotData d(a.robot);
        const IkResult ik =
            inverseKinematics(a.robot, obj, a.grasp, p_O, R_O, jointRangeMidpoint(a.robot), d);
        ASSERT_TRUE(ik.converged) << "agent " << i;
        ASSERT_TRUE(ik.within_limits) << "agent " << i;
        forwardKinematics(a.robot, d, ik.q);
        computeJacobian(a.robot, d);
        GraspKinematicsTpl<double> gk;
        computeGraspKinematics(a.robot, obj, a.grasp, d, VecJ<double>::Zero(a.nq()), gk);
        EXPECT_LT((gk.p_O - p_O).norm(), 1e-9);
        EXPECT_GT(std::abs(manipulabilityDeterminant(d)), spec.det_eps);
        std::array<WorldEllipsoid<double>, kMaxVolumes> v;
        const int nv = agentVolumes(a.robot, d, v);
        vols.emplace_back(v.begin(), v.begin() + nv);
      }
      const WorldEllipsoid<double> ov = objectVolume<double>(obj, p_O, R_O);
      for (const Ellipsoid& o : spec.obstacles) {
        const WorldEllipsoid<double> ow = toWorld<double>(o);
        EXPECT_GT(ellipsoidSignedDistance(ov, ow), 0.0);
        for (const auto& va : vols)
          for (const auto& e : va) EXPECT_GT(ellipsoidSignedDistance(e, ow), 0.0);
      }
      for (std::size_t a = 0; a < vols.size(); ++a)
        for (std::size_t b = a + 1; b < vols.size(); ++b)
          for (const auto& ea : vols[a])
            for (const auto& eb : vols[b]) EXPECT_GT(ellipsoidSignedDistance(ea, eb), 0.0);
    }
  }
}

TEST(ScenarioGenerator, CheckRejectsBlockedAndUnreachableScenarios) {
  const GeneratorOptions opt;
  GeneratorOptions one;
  one.obstacles = 1;
  const ScenarioSpec good = generateScenario(3, one);
  ASSERT_EQ(checkGeneratedScenario(good, opt), "");
  // an obstacle just beside the goal: the object ends too close to it
  ScenarioSpec s = good;
  Ellipsoid e;
  e.semi_axes.setConstant(0.3);
  e.center = Eigen::Vector3d(s.object.goal(0) + 0.75 * s.object.size->x() + 0.35, s.object.goal(1),
                             s.object.goal(2));
  s.obstacles.push_back(e);
  EXPECT_NE(checkGeneratedScenario(s, opt).find("goal: obstacles[1]"), std::string::npos)
      << checkGeneratedScenario(s, opt);
  // a goal out of the arms' reach in height
  s = good;
  s.object.goal(2) = 2.5;
  EXPECT_NE(checkGeneratedScenario(s, opt).find("goal"), std::string::npos);
  // a goal height that reaches, but with an arm at its joint limit's margin
  s = good;
  s.object.goal(2) = 0.26;
  EXPECT_NE(checkGeneratedScenario(s, opt), "");
  // an invalid spec is reported through buildScenario's message
  s = good;
  s.agents[0].load_share += 0.5;
  EXPECT_NE(checkGeneratedScenario(s, opt).find("load_share"), std::string::npos);
}

TEST(ScenarioGenerator, ImpossibleMarginsGiveUpWithAnError) {
  GeneratorOptions o;
  o.obstacles = 1;
  o.max_attempts = 5;
  o.obstacle_margin = 100.0;  // no obstacle near the path can be this far from the team
  try {
    generateScenario(9, o);
    FAIL() << "expected ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("seed 9"), std::string::npos) << e.what();
  }
}

TEST(ScalingScenario, EveryTeamSizeIsValidReachableAndClear) {
  GeneratorOptions strict;  // the generator's own acceptance margins
  for (int n = kMinAgents; n <= kMaxAgents; ++n) {
    SCOPED_TRACE("agents " + std::to_string(n));
    const ScenarioSpec s = scalingScenario(n, 7.0);
    EXPECT_EQ(s.name, "scaling-" + std::to_string(n));
    ASSERT_EQ(static_cast<int>(s.agents.size()), n);
    EXPECT_DOUBLE_EQ(s.duration, 7.0);
    EXPECT_TRUE(s.obstacles.empty());
    // reachable at the goal by inverse kinematics within the joint limits, clear of each other
    // and far from singular at the start and the goal, and buildScenario accepts it
    EXPECT_EQ(checkGeneratedScenario(s, strict), "");
    double shares = 0.0;
    int north = 0;
    for (const AgentSpec& a : s.agents) {
      shares += a.load_share;
      north += a.name.rfind("north", 0) == 0 ? 1 : 0;
    }
    EXPECT_NEAR(shares, 1.0, 1e-12);
    EXPECT_EQ(north, (n + 1) / 2);
    EXPECT_EQ(s.agents.front().name, "north1");  // the leader
    EXPECT_NEAR(s.object.mass, kScalingMassPerAgent * n, 1e-9);
    // the same N, the same scenario
    EXPECT_EQ(yamlOf(s), yamlOf(scalingScenario(n, 7.0)));
  }
}

TEST(ScalingScenario, SizesAndDurationsOutOfRangeThrow) {
  EXPECT_THROW(scalingScenario(kMinAgents - 1), ScenarioError);
  EXPECT_THROW(scalingScenario(kMaxAgents + 1), ScenarioError);
  EXPECT_THROW(scalingScenario(4, 0.0), ScenarioError);
  EXPECT_THROW(scalingScenario(4, std::nan("")), ScenarioError);
  try {
    scalingScenario(17);
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("agents: 2 to 16 expected, got 17"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace cotrans
