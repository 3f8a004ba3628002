#include "cotrans/problem/transport_problem.hpp"

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../robot_compare.hpp"
#include "cotrans/io/scenario_yaml.hpp"

namespace cotrans {
namespace {

ProblemSpec paperSpec() {
  return paperScenario().spec();
}

// the error of building `spec`; empty when it builds
std::string errorOf(const ProblemSpec& spec) {
  try {
    buildTransportProblem(spec, "code");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

void expectError(const ProblemSpec& spec, const std::string& field, const std::string& what) {
  const std::string msg = errorOf(spec);
  ASSERT_FALSE(msg.empty()) << "built without error; expected one at " << field;
  EXPECT_NE(msg.find("code: " + field + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find(what), std::string::npos) << msg;
}

// a preset is a shortcut of its chain: the problem built from either has the same robots, every
// field (the arm joints' limits shrunk by epsilons.joint in both, the gravity the problem's)
TEST(TransportProblem, PresetsAndTheirChainsBuildTheSameRobots) {
  ProblemSpec spec = paperSpec();
  spec.gravity = Eigen::Vector3d(0.1, 0.2, -9.0);
  const TransportProblem presets = buildTransportProblem(spec, "presets");
  expandRobotPresets(spec);
  for (const AgentSpec& a : spec.agents) EXPECT_EQ(a.type, RobotType::kChain) << a.name;
  const TransportProblem chains = buildTransportProblem(spec, "chains");
  ASSERT_EQ(chains.numAgents(), presets.numAgents());
  for (int i = 0; i < presets.numAgents(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    test::expectSameRobot(chains.team().robots[ui], presets.team().robots[ui]);
    test::expectSameRobot(chains.agents()[ui].robot, presets.agents()[ui].robot);
    EXPECT_EQ(chains.team().robots[ui].gravity, spec.gravity);
    EXPECT_EQ(chains.q0()[ui], presets.q0()[ui]);
  }
  // the shrink of the arm joints (paper: [0, pi/2] - epsilons.joint on each side)
  EXPECT_EQ(chains.team().robots[0].joints[2].lower, 0.05);
  EXPECT_EQ(spec.agents[0].chain.joints[2].lower, 0.0);
}

TEST(TransportProblem, FloatingPresetIsItsChain) {
  AgentSpec a;
  a.name = "aerial";
  a.type = RobotType::kFloatingBaseManipulator;
  a.floating = defaultAerialManipulatorParams();
  test::expectSameRobot(robotChainOf(a),
                        makeFloatingBaseManipulator("aerial", defaultAerialManipulatorParams()));
  a.type = RobotType::kChain;
  a.chain = robotChainOf(a);
  a.chain.passive_damping = 1.5;
  EXPECT_EQ(robotChainOf(a).passive_damping, 1.5);  // a chain stays as it is
}

// a chain given in code is checked field by field like one read from a file
TEST(TransportProblem, ChainRangesNameTheField) {
  ProblemSpec base = paperSpec();
  expandRobotPresets(base);
  const std::string r0 = "agents[0].robot";
  ProblemSpec s = base;
  while (s.agents[0].chain.joints.size() <= static_cast<std::size_t>(kMaxJoints)) {
    s.agents[0].chain.joints.push_back(s.agents[0].chain.joints[3]);
    s.agents[0].chain.links.push_back(s.agents[0].chain.links[3]);
  }
  expectError(s, r0 + ".joints", "between 1 and 12 joints expected");
  s = base;
  s.agents[0].chain.links.pop_back();
  expectError(s, r0 + ".joints", "one link per joint expected");
  s = base;
  s.agents[0].chain.links[2].mass = -1.0;
  expectError(s, r0 + ".joints[2].link.mass", "kg");
  s = base;
  s.agents[0].chain.links[2].inertia(0, 1) = 0.01;
  expectError(s, r0 + ".joints[2].link.inertia", "symmetric");
  s = base;
  s.agents[1].chain.joints[3].velocity_limit = -1.0;
  expectError(s, "agents[1].robot.joints[3].velocity_limit", "expected");
  s = base;
  s.agents[1].chain.arm_joints = {2, 4};
  expectError(s, "agents[1].robot.arm_joints[1]", "joint index in [0, 4)");
  s = base;
  s.agents[1].chain.passive_damping = -1.0;
  expectError(s, "agents[1].robot.passive_damping", "expected");
  s = base;
  s.agents[1].chain.ee.p.x() = 1e6;
  expectError(s, "agents[1].robot.ee.p[0]", "m expected");
  // the consistency checks are RobotModel::validate's, passed on with the path
  s = base;
  s.agents[2].chain.joints[2].axis = Eigen::Vector3d(0, 1, 1);
  expectError(s, "agents[2].robot", "robot 'agent3': joints[2] (a1).axis: unit vector expected");
}

// a goal sent to the running team (checkGoal): the loader's checks of object.goal (size, range,
// reachable inside the joint limits) and the goal pose's hard constraints, each with its reason
TEST(TransportProblem, CheckGoalGivesEachReasonAndAcceptsTheMovedPaperGoal) {
  const TransportProblem p = buildTransportProblem(paperSpec(), "paper");
  const double z = 0.2 + std::sqrt(0.5), y = -(1.5 + std::sqrt(0.5)), pi2 = std::acos(0.0);
  EXPECT_FALSE(checkGoal(p, {4.0, y, z, pi2}).has_value()) << "the paper's goal at x = 4 m";
  EXPECT_FALSE(checkGoal(p, {p.x_des().begin(), p.x_des().end()}).has_value());
  const auto fault = [&](const std::vector<double>& x) {
    const std::optional<GoalRefusal> r = checkGoal(p, x);
    return r ? std::string(toString(r->fault)) : std::string("valid");
  };
  EXPECT_EQ(fault({4.0, y, z}), "size");
  EXPECT_EQ(fault({4.0, y, z, pi2, 0.0}), "size");
  EXPECT_EQ(fault({std::nan(""), y, z, pi2}), "non_finite");
  EXPECT_EQ(fault({4.0, std::numeric_limits<double>::infinity(), z, pi2}), "non_finite");
  EXPECT_EQ(fault({4e3, y, z, pi2}), "range");
  EXPECT_EQ(fault({2.5, y, 1.0, pi2}), "obstacle") << "the obstacle's centre";
  EXPECT_EQ(fault({4.0, y, 5.0, pi2}), "unreachable") << "5 m up: beyond the arms";
  // the loader's own check of object.goal is the same function: the same words
  ProblemSpec spec = paperSpec();
  spec.object.goal(2) = 5.0;
  expectError(spec, "object.goal", "cannot reach the goal inside its joint limits");
  const std::optional<GoalRefusal> r = checkGoal(p, {5.0, y, 5.0, pi2});
  ASSERT_TRUE(r.has_value());
  EXPECT_NE(errorOf(spec).find(r->detail), std::string::npos)
      << errorOf(spec) << " / " << r->detail;
}

}  // namespace
}  // namespace cotrans
