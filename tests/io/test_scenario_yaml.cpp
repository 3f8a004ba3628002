#include "cotrans/io/scenario_limits.hpp"
#include "cotrans/io/scenario_yaml.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "../robot_compare.hpp"

namespace cotrans {
namespace {

const std::string kDir = COTRANS_SOURCE_DIR "/scenarios/";

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// the values of a built scenario, compared field by field (the coded paper example below has
// only some of them)
struct ScenarioValues {
  std::string name = "paper";
  TeamModel team;
  std::vector<CoupledAgentModel> agents;
  std::vector<VecJ<double>> q0;
  VecT<double> x_des;
  std::vector<Ellipsoid> obstacles;
  double dt = 0.1, duration = 60.0, plant_dt = 1e-3;
  AgentOcpSettings leader, follower;
  std::vector<AgentOcpSettings> agent_settings;  ///< empty: the leader's, then the follower's
  NlpSolverSettings solver;
  double converged_position = 1e-2, converged_orientation = 1e-2;
  const AgentOcpSettings& settingsOf(int i) const {
    if (static_cast<std::size_t>(i) < agent_settings.size())
      return agent_settings[static_cast<std::size_t>(i)];
    return i == 0 ? leader : follower;
  }
};

ScenarioValues valuesOf(const Scenario& sc) {
  ScenarioValues v;
  v.name = sc.name();
  v.team = sc.team();
  v.agents = sc.agents();
  v.q0 = sc.q0();
  v.x_des = sc.x_des();
  v.obstacles = sc.obstacles();
  v.dt = sc.dt();
  v.duration = sc.duration();
  v.plant_dt = sc.plant_dt();
  v.leader = sc.settingsOf(0);
  v.follower = sc.settingsOf(1);
  v.agent_settings = sc.agentSettings();
  v.solver = sc.solver();
  v.converged_position = sc.converged_position();
  v.converged_orientation = sc.converged_orientation();
  return v;
}

// the paper's team written in code from the paper's numbers (Section 5, exact sqrt(2) values;
// docs/model.md), independently of paper.yaml: what the file must reproduce bit for bit
struct CodedPaperTeam {
  TeamModel team;
  std::vector<CoupledAgentModel> agents;
  std::vector<VecJ<double>> q_start;
  VecT<double> x_O_goal;
  Ellipsoid obstacle;
};

CodedPaperTeam codedPaperTeam() {
  constexpr double pi = std::numbers::pi;
  const double s2 = std::sqrt(2.0), eps = 0.05;  // eps: epsilons.joint
  CodedPaperTeam ex;
  ObjectModel obj;
  obj.name = "plate";
  obj.mass = 0.5;
  const Eigen::Vector3d sq = Eigen::Vector3d(1.0, 0.05, 1.0).cwiseAbs2();  // a 1 x 0.05 x 1 box
  obj.inertia =
      (obj.mass / 12.0 * Eigen::Vector3d(sq.y() + sq.z(), sq.x() + sq.z(), sq.x() + sq.y()))
          .asDiagonal();
  obj.volume.semi_axes = Eigen::Vector3d(0.75, 0.1, 0.75);
  obj.task = {TaskComponent::kVx, TaskComponent::kVy, TaskComponent::kVz, TaskComponent::kWx};
  const double yB = -(3.0 + s2);
  ex.q_start = {VecJ<double>(Eigen::Vector4d(0.5, 0.0, pi / 4, pi / 4)),
                VecJ<double>(Eigen::Vector4d(0.0, yB, -pi / 4, -pi / 4)),
                VecJ<double>(Eigen::Vector4d(-0.5, yB, -pi / 4, -pi / 4))};
  ex.x_O_goal = VecT<double>(Eigen::Vector4d(5.0, -(1.5 + s2 / 2), 0.2 + s2 / 2, pi / 2));
  ex.team.object = obj;
  const double dx[3] = {-0.5, 0.0, 0.5}, eta[3] = {0.0, pi, pi}, c[3] = {0.3, 0.5, 0.2};
  for (int i = 0; i < 3; ++i) {
    PlanarMobileManipulatorParams p;
    p.a1_lower = i == 0 ? eps : -pi / 2 + eps;  // agent 3 mirrors agent 2 (erratum)
    p.a1_upper = i == 0 ? pi / 2 - eps : -eps;
    p.a2_lower = -pi / 2 + eps;
    p.a2_upper = pi / 2 - eps;
    CoupledAgentModel a;
    a.robot = makePlanarMobileManipulator("agent" + std::to_string(i + 1), p);
    a.object = obj;
    a.grasp.p_EO = Eigen::Vector3d(dx[i], 0.0, 0.5);
    a.grasp.R_EO = axisAngle<double>(Eigen::Vector3d::UnitX(), eta[i]);
    a.c = c[i];
    ex.team.robots.push_back(a.robot);
    ex.team.grasps.push_back(a.grasp);
    ex.agents.push_back(a);
  }
  ex.obstacle.center = Eigen::Vector3d(2.5, -(1.5 + s2 / 2), 1.0);
  ex.obstacle.semi_axes = Eigen::Vector3d::Constant(std::sqrt(0.2));
  return ex;
}

// the paper scenario as it was built in code before scenario files existed
ScenarioValues codedPaperScenario() {
  const CodedPaperTeam ex = codedPaperTeam();
  ScenarioValues s;
  s.name = "paper";
  s.team = ex.team;
  s.agents = ex.agents;
  s.q0 = ex.q_start;
  s.x_des = ex.x_O_goal;
  s.obstacles = {ex.obstacle};
  s.plant_dt = 0.01;  // chosen (paper.yaml): RK4 step and constraint-check grid
  const int m = 4;
  AgentOcpSettings o;
  o.horizon = 5;
  o.dt = s.dt;
  o.substeps = 1;
  o.Q = Eigen::VectorXd::Constant(2 * m, 0.5);
  o.P = Eigen::VectorXd::Constant(2 * m, 0.5);
  o.R = Eigen::VectorXd::Constant(m, 0.5);
  o.u_max = Eigen::VectorXd::Constant(m, 8.5);
  o.du_max = 40.0;
  o.det_eps = 0.01;
  o.clearance = 0.1;
  o.speed_margin = 0.05;
  o.position_margin = 0.01;
  o.det_margin = 0.05;
  o.brake_gain = 5.0;
  o.track_tolerance = 0.05;
  o.terminal = TerminalMode::kOff;
  o.epsilon_terminal = 0.01;
  o.terminal_penalty = 100.0;
  o.track_weight = Eigen::VectorXd::Constant(2 * m, 1e3);
  o.num_obstacles = static_cast<int>(s.obstacles.size());
  int others = 0;
  for (const Link& l : ex.team.robots[0].links) others += static_cast<int>(l.volumes.size());
  o.num_other_volumes = 2 * others;
  s.leader = o;
  s.leader.role = AgentRole::kLeader;
  s.leader.num_attached_volumes = 2 * others;
  s.leader.follower_arm_speed_limits = {ex.team.robots[1].arm_speed_limit,
                                        ex.team.robots[2].arm_speed_limit};
  for (int l = 1; l < 3; ++l) {
    const RobotModel& rl = ex.team.robots[static_cast<std::size_t>(l)];
    Eigen::VectorXd lo(rl.nq()), hi(rl.nq());
    for (int j = 0; j < rl.nq(); ++j) {
      lo(j) = rl.joints[static_cast<std::size_t>(j)].lower;
      hi(j) = rl.joints[static_cast<std::size_t>(j)].upper;
    }
    s.leader.follower_q_lower.push_back(lo);
    s.leader.follower_q_upper.push_back(hi);
  }
  s.follower = o;
  s.follower.role = AgentRole::kFollower;
  s.solver.max_iterations = 200;
  s.solver.tolerance = 1e-6;
  s.solver.max_cpu_time_s = 2.0;
  s.solver.warm_start = true;
  return s;
}

// exact equality of every number: the file must reproduce the coded values bit for bit
using test::expectSameEllipsoid;
using test::expectSameRobot;

void expectSameObject(const ObjectModel& a, const ObjectModel& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.mass, b.mass);
  EXPECT_EQ(a.inertia, b.inertia);
  expectSameEllipsoid(a.volume, b.volume, "object volume");
  EXPECT_EQ(a.task, b.task);
  EXPECT_EQ(a.gravity, b.gravity);
}

void expectSameSettings(const AgentOcpSettings& a, const AgentOcpSettings& b,
                        const std::string& w) {
  EXPECT_EQ(a.role, b.role) << w;
  EXPECT_EQ(a.horizon, b.horizon) << w;
  EXPECT_EQ(a.dt, b.dt) << w;
  EXPECT_EQ(a.substeps, b.substeps) << w;
  EXPECT_EQ(a.Q, b.Q) << w;
  EXPECT_EQ(a.R, b.R) << w;
  EXPECT_EQ(a.P, b.P) << w;
  EXPECT_EQ(a.terminal, b.terminal) << w;
  EXPECT_EQ(a.epsilon_terminal, b.epsilon_terminal) << w;
  EXPECT_EQ(a.terminal_penalty, b.terminal_penalty) << w;
  EXPECT_EQ(a.u_max, b.u_max) << w;
  EXPECT_EQ(a.du_max, b.du_max) << w;
  EXPECT_EQ(a.det_eps, b.det_eps) << w;
  EXPECT_EQ(a.clearance, b.clearance) << w;
  EXPECT_EQ(a.track_weight, b.track_weight) << w;
  EXPECT_EQ(a.gravity_compensated_cost, b.gravity_compensated_cost) << w;
  EXPECT_EQ(a.lqr_terminal_weight, b.lqr_terminal_weight) << w;
  EXPECT_EQ(a.num_obstacles, b.num_obstacles) << w;
  EXPECT_EQ(a.num_other_volumes, b.num_other_volumes) << w;
  EXPECT_EQ(a.num_attached_volumes, b.num_attached_volumes) << w;
  EXPECT_EQ(a.follower_arm_speed_limits, b.follower_arm_speed_limits) << w;
  EXPECT_EQ(a.speed_margin, b.speed_margin) << w;
  EXPECT_EQ(a.position_margin, b.position_margin) << w;
  EXPECT_EQ(a.det_margin, b.det_margin) << w;
  EXPECT_EQ(a.brake_gain, b.brake_gain) << w;
  EXPECT_EQ(a.recovery, b.recovery) << w;
  EXPECT_EQ(a.recovery_penalty, b.recovery_penalty) << w;
  EXPECT_EQ(a.track_tolerance, b.track_tolerance) << w;
  ASSERT_EQ(a.follower_q_lower.size(), b.follower_q_lower.size()) << w;
  for (std::size_t f = 0; f < a.follower_q_lower.size(); ++f) {
    EXPECT_EQ(a.follower_q_lower[f], b.follower_q_lower[f]) << w;
    EXPECT_EQ(a.follower_q_upper[f], b.follower_q_upper[f]) << w;
  }
}

void expectSameScenario(const ScenarioValues& a, const ScenarioValues& b) {
  EXPECT_EQ(a.name, b.name);
  ASSERT_EQ(a.team.agents(), b.team.agents());
  for (int i = 0; i < a.team.agents(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    expectSameRobot(a.team.robots[ui], b.team.robots[ui]);
    expectSameRobot(a.agents[ui].robot, b.agents[ui].robot);
    EXPECT_EQ(a.team.grasps[ui].p_EO, b.team.grasps[ui].p_EO) << i;
    EXPECT_EQ(a.team.grasps[ui].R_EO, b.team.grasps[ui].R_EO) << i;
    EXPECT_EQ(a.agents[ui].grasp.p_EO, b.agents[ui].grasp.p_EO) << i;
    EXPECT_EQ(a.agents[ui].grasp.R_EO, b.agents[ui].grasp.R_EO) << i;
    EXPECT_EQ(a.agents[ui].c, b.agents[ui].c) << i;
    expectSameObject(a.agents[ui].object, b.agents[ui].object);
    EXPECT_EQ(a.q0[ui], b.q0[ui]) << i;
    expectSameSettings(a.settingsOf(i), b.settingsOf(i), "agent " + std::to_string(i));
  }
  expectSameObject(a.team.object, b.team.object);
  EXPECT_EQ(a.x_des, b.x_des);
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (std::size_t j = 0; j < a.obstacles.size(); ++j)
    expectSameEllipsoid(a.obstacles[j], b.obstacles[j], "obstacle");
  EXPECT_EQ(a.dt, b.dt);
  EXPECT_EQ(a.duration, b.duration);
  EXPECT_EQ(a.plant_dt, b.plant_dt);
  expectSameSettings(a.leader, b.leader, "leader");
  expectSameSettings(a.follower, b.follower, "follower");
  EXPECT_EQ(a.solver.max_iterations, b.solver.max_iterations);
  EXPECT_EQ(a.solver.tolerance, b.solver.tolerance);
  EXPECT_EQ(a.solver.constraint_tolerance, b.solver.constraint_tolerance);
  EXPECT_EQ(a.solver.max_cpu_time_s, b.solver.max_cpu_time_s);
  EXPECT_EQ(a.solver.warm_start, b.solver.warm_start);
  EXPECT_EQ(a.solver.print_level, b.solver.print_level);
  EXPECT_EQ(a.converged_position, b.converged_position);
  EXPECT_EQ(a.converged_orientation, b.converged_orientation);
}

void expectSameScenario(const Scenario& a, const ScenarioValues& b) {
  expectSameScenario(valuesOf(a), b);
}

void expectSameScenario(const Scenario& a, const Scenario& b) {
  expectSameScenario(valuesOf(a), valuesOf(b));
}

TEST(ScenarioYaml, PaperFileReproducesTheCodedPaperExample) {
  const ScenarioValues coded = codedPaperScenario();
  expectSameScenario(loadScenarioFile(kDir + "paper.yaml"), coded);
  expectSameScenario(paperScenario(), coded);
}

TEST(ScenarioYaml, BuiltInPaperScenarioIsTheShippedFile) {
  EXPECT_EQ(std::string(paperScenarioYaml()), readFile(kDir + "paper.yaml"));
}

TEST(ScenarioYaml, EffectiveYamlRoundTripsEveryShippedScenario) {
  for (const char* f :
       {"paper.yaml", "four_agents.yaml", "two_obstacles.yaml", "aerial.yaml", "chain_arms.yaml",
        "underwater_pair.yaml", "aerial_team.yaml", "mixed_team.yaml"}) {
    SCOPED_TRACE(f);
    const Scenario a = loadScenarioFile(kDir + f);
    const std::string y = scenarioToYaml(a);
    const Scenario b = loadScenarioString(y, "effective.yaml");
    expectSameScenario(a, b);
    EXPECT_EQ(scenarioToYaml(b), y);
  }
}
// every field of the description of `sa` against that of `sb`, which was read from sa's
// effective YAML: what sa leaves to be derived (a grasp, a start configuration, a chain's task)
// is compared with its derived value
void expectSameRobotParams(const AgentSpec& a, const AgentSpec& b, const std::string& w) {
  const PlanarMobileManipulatorParams &pa = a.planar, &pb = b.planar;
  EXPECT_EQ(pa.h, pb.h) << w;
  EXPECT_EQ(pa.l1, pb.l1) << w;
  EXPECT_EQ(pa.l2, pb.l2) << w;
  EXPECT_EQ(pa.base_mass, pb.base_mass) << w;
  EXPECT_EQ(pa.link_mass, pb.link_mass) << w;
  EXPECT_EQ(pa.link_radius, pb.link_radius) << w;
  EXPECT_EQ(pa.base_size, pb.base_size) << w;
  EXPECT_EQ(pa.base_volume, pb.base_volume) << w;
  EXPECT_EQ(pa.link_volume_radius, pb.link_volume_radius) << w;
  EXPECT_EQ(pa.a1_lower, pb.a1_lower) << w;
  EXPECT_EQ(pa.a1_upper, pb.a1_upper) << w;
  EXPECT_EQ(pa.a2_lower, pb.a2_lower) << w;
  EXPECT_EQ(pa.a2_upper, pb.a2_upper) << w;
  EXPECT_EQ(pa.base_speed_limit, pb.base_speed_limit) << w;
  EXPECT_EQ(pa.arm_speed_limit, pb.arm_speed_limit) << w;
  const FloatingBaseManipulatorParams &fa = a.floating, &fb = b.floating;
  EXPECT_EQ(fa.base_mass, fb.base_mass) << w;
  EXPECT_EQ(fa.base_inertia, fb.base_inertia) << w;
  EXPECT_EQ(fa.base_volume, fb.base_volume) << w;
  EXPECT_EQ(fa.base_buoyancy_volume, fb.base_buoyancy_volume) << w;
  EXPECT_EQ(fa.base_buoyancy_center, fb.base_buoyancy_center) << w;
  EXPECT_EQ(fa.link_radius, fb.link_radius) << w;
  EXPECT_EQ(fa.theta_limit, fb.theta_limit) << w;
  EXPECT_EQ(fa.arm_speed_limit, fb.arm_speed_limit) << w;
  EXPECT_EQ(fa.nullspace_damping, fb.nullspace_damping) << w;
  EXPECT_EQ(fa.nullspace_stiffness, fb.nullspace_stiffness) << w;
  ASSERT_EQ(fa.arm.size(), fb.arm.size()) << w;
  for (std::size_t k = 0; k < fa.arm.size(); ++k) {
    const ArmJointSpec &ja = fa.arm[k], &jb = fb.arm[k];
    EXPECT_EQ(ja.axis, jb.axis) << w << " arm " << k;
    EXPECT_EQ(ja.origin.p, jb.origin.p) << w << " arm " << k;
    EXPECT_EQ(ja.origin.R, jb.origin.R) << w << " arm " << k;
    EXPECT_EQ(ja.length, jb.length) << w << " arm " << k;
    EXPECT_EQ(ja.mass, jb.mass) << w << " arm " << k;
    EXPECT_EQ(ja.buoyancy_volume, jb.buoyancy_volume) << w << " arm " << k;
    EXPECT_EQ(ja.lower, jb.lower) << w << " arm " << k;
    EXPECT_EQ(ja.upper, jb.upper) << w << " arm " << k;
  }
}

void expectSameProblemSpec(const Scenario& sa, const Scenario& sb) {
  const ProblemSpec &a = sa.spec(), &b = sb.spec();
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.dt, b.dt);
  EXPECT_EQ(a.horizon, b.horizon);
  EXPECT_EQ(a.gravity, b.gravity);
  EXPECT_EQ(a.fluid_density, b.fluid_density);
  EXPECT_EQ(a.object.name, b.object.name);
  EXPECT_EQ(a.object.mass, b.object.mass);
  ASSERT_EQ(a.object.size.has_value(), b.object.size.has_value());
  if (a.object.size) {
    EXPECT_EQ(*a.object.size, *b.object.size);
  }
  EXPECT_EQ(a.object.inertia, b.object.inertia);
  expectSameEllipsoid(a.object.volume, b.object.volume, "object volume");
  EXPECT_EQ(a.object.task, b.object.task);
  EXPECT_EQ(a.object.start, b.object.start);
  EXPECT_EQ(a.object.goal, b.object.goal);
  ASSERT_EQ(a.agents.size(), b.agents.size());
  for (std::size_t i = 0; i < a.agents.size(); ++i) {
    const AgentSpec &aa = a.agents[i], &ab = b.agents[i];
    const std::string w = "agent " + std::to_string(i);
    EXPECT_EQ(aa.name, ab.name) << w;
    EXPECT_EQ(aa.type, ab.type) << w;
    expectSameRobotParams(aa, ab, w);
    RobotModel chain = aa.chain;
    if (aa.type == RobotType::kChain && chain.task.empty()) chain.task = a.object.task;
    expectSameRobot(chain, ab.chain);
    const Grasp ga = aa.grasp.value_or(sa.team().grasps[i]);
    ASSERT_TRUE(ab.grasp.has_value()) << w;
    EXPECT_EQ(ga.p_EO, ab.grasp->p_EO) << w;
    EXPECT_EQ(ga.R_EO, ab.grasp->R_EO) << w;
    EXPECT_EQ(aa.load_share, ab.load_share) << w;
    ASSERT_EQ(aa.u_max.size(), ab.u_max.size()) << w;
    EXPECT_EQ(aa.u_max, ab.u_max) << w;
    EXPECT_EQ(aa.du_max, ab.du_max) << w;
    ASSERT_TRUE(ab.q.has_value()) << w;
    EXPECT_EQ(aa.q.value_or(sa.q0()[i]), *ab.q) << w;
  }
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (std::size_t j = 0; j < a.obstacles.size(); ++j)
    expectSameEllipsoid(a.obstacles[j], b.obstacles[j], "obstacle " + std::to_string(j));
  for (const auto& [wa, wb] : {std::pair{&a.Q, &b.Q}, std::pair{&a.R, &b.R}, std::pair{&a.P, &b.P},
                               std::pair{&a.track_weight, &b.track_weight}}) {
    ASSERT_EQ(wa->size(), wb->size());
    EXPECT_EQ(*wa, *wb);
  }
  EXPECT_EQ(a.epsilon_terminal, b.epsilon_terminal);
  EXPECT_EQ(a.det_eps, b.det_eps);
  EXPECT_EQ(a.joint_eps, b.joint_eps);
  EXPECT_EQ(a.clearance, b.clearance);
  EXPECT_EQ(a.converged_position, b.converged_position);
  EXPECT_EQ(a.converged_orientation, b.converged_orientation);
}

// the run's fields of the description (ScenarioSpec beyond ProblemSpec)
void expectSameRunSpec(const ScenarioSpec& a, const ScenarioSpec& b) {
  EXPECT_EQ(a.duration, b.duration);
  EXPECT_EQ(a.plant_dt, b.plant_dt);
  const ControllerSpec &ca = a.controller, &cb = b.controller;
  EXPECT_EQ(ca.substeps, cb.substeps);
  EXPECT_EQ(ca.terminal, cb.terminal);
  EXPECT_EQ(ca.terminal_penalty, cb.terminal_penalty);
  EXPECT_EQ(ca.speed_margin, cb.speed_margin);
  EXPECT_EQ(ca.position_margin, cb.position_margin);
  EXPECT_EQ(ca.det_margin, cb.det_margin);
  EXPECT_EQ(ca.brake_gain, cb.brake_gain);
  EXPECT_EQ(ca.recovery, cb.recovery);
  EXPECT_EQ(ca.recovery_penalty, cb.recovery_penalty);
  EXPECT_EQ(ca.disturbance_gain, cb.disturbance_gain);
  EXPECT_EQ(ca.track_tolerance, cb.track_tolerance);
  EXPECT_EQ(ca.gravity_compensated_cost, cb.gravity_compensated_cost);
  EXPECT_EQ(ca.lqr_terminal_weight, cb.lqr_terminal_weight);
  EXPECT_EQ(ca.carry_follower_volumes, cb.carry_follower_volumes);
  EXPECT_EQ(ca.carry_lower_priority_volumes, cb.carry_lower_priority_volumes);
  EXPECT_EQ(ca.bound_follower_arm_speeds, cb.bound_follower_arm_speeds);
  EXPECT_EQ(ca.bound_follower_joints, cb.bound_follower_joints);
  EXPECT_EQ(ca.bound_follower_singularity, cb.bound_follower_singularity);
  EXPECT_EQ(ca.exact_follower_kinematics, cb.exact_follower_kinematics);
  EXPECT_EQ(ca.bound_follower_inputs, cb.bound_follower_inputs);
  EXPECT_EQ(ca.follower_input_margin, cb.follower_input_margin);
  EXPECT_EQ(a.solver.max_iterations, b.solver.max_iterations);
  EXPECT_EQ(a.solver.tolerance, b.solver.tolerance);
  EXPECT_EQ(a.solver.constraint_tolerance, b.solver.constraint_tolerance);
  EXPECT_EQ(a.solver.max_cpu_time_s, b.solver.max_cpu_time_s);
  EXPECT_EQ(a.solver.warm_start, b.solver.warm_start);
  EXPECT_EQ(a.solver.print_level, b.solver.print_level);
  const PlantSpec &pa = a.plant, &pb = b.plant;
  EXPECT_EQ(pa.type, pb.type);
  EXPECT_EQ(pa.weld_solref, pb.weld_solref);
  EXPECT_EQ(pa.weld_solimp, pb.weld_solimp);
  EXPECT_EQ(pa.mujoco_timestep, pb.mujoco_timestep);
  EXPECT_EQ(pa.joint_damping, pb.joint_damping);
  EXPECT_EQ(pa.joint_friction, pb.joint_friction);
  EXPECT_EQ(pa.mismatch.mass_scale, pb.mismatch.mass_scale);
  EXPECT_EQ(pa.mismatch.inertia_scale, pb.mismatch.inertia_scale);
  EXPECT_EQ(pa.mismatch.range, pb.mismatch.range);
  EXPECT_EQ(pa.mismatch.seed, pb.mismatch.seed);
  EXPECT_EQ(pa.noise_q, pb.noise_q);
  EXPECT_EQ(pa.noise_qd, pb.noise_qd);
  EXPECT_EQ(pa.seed, pb.seed);
}

// every file in scenarios/ (also one added later) is written through the emitter, read back and
// written again: the same text, so the same digest, and the same description field by field
TEST(ScenarioYaml, EveryShippedScenarioIsWrittenReadAndWrittenAgainIdentically) {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(kDir))
    if (entry.path().extension() == ".yaml") files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 6u);
  for (const std::string& f : files) {
    SCOPED_TRACE(f);
    for (const bool expand : {false, true}) {
      SCOPED_TRACE(expand ? "robots expanded" : "robots as given");
      const YamlOptions opts{.expand_robots = expand};
      const Scenario a = loadScenarioFile(f);
      const std::string y = scenarioToYaml(a, opts);
      const Scenario b = loadScenarioString(y, "effective.yaml");
      EXPECT_EQ(scenarioToYaml(b, opts), y);
      if (!expand) {
        EXPECT_EQ(scenarioDigest(b), scenarioDigest(a));
        expectSameProblemSpec(a, b);
      }
      expectSameRunSpec(a.spec(), b.spec());
      expectSameScenario(a, b);
    }
  }
}

// names YAML would read as something else or that need quoting or escaping (quotes, a colon, a
// comment sign, flow indicators, null, true, a tab, a newline, non-ASCII) are written by the
// emitter so that they read back as the same strings
TEST(ScenarioYaml, NamesThatNeedQuotingRoundTrip) {
  const Scenario a = loadScenarioFile(kDir + "chain_arms.yaml").edited([](ScenarioSpec& s) {
    s.name = "a \"quoted\" name: #1, {x} [y] & *z 'ü'";
    s.object.name = "null";
    s.agents[0].name = "true";
    s.agents[1].name = "~";
    s.agents[2].name = "- 1.5";
    RobotModel& r = s.agents[1].chain;
    r.joints[0].name = "x: y";
    r.joints[1].name = "a\\b";
    r.joints[2].name = "tab\there";
    r.links[0].name = "new\nline";
    r.links[1].name = "";
  });
  const std::string y = scenarioToYaml(a);
  const Scenario b = loadScenarioString(y, "names.yaml");
  EXPECT_EQ(b.spec().name, a.spec().name);
  EXPECT_EQ(b.spec().object.name, "null");
  EXPECT_EQ(b.spec().agents[0].name, "true");
  EXPECT_EQ(b.spec().agents[1].name, "~");
  EXPECT_EQ(b.spec().agents[2].name, "- 1.5");
  EXPECT_EQ(b.spec().agents[1].chain.joints[2].name, "tab\there");
  EXPECT_EQ(b.spec().agents[1].chain.links[0].name, "new\nline");
  expectSameProblemSpec(a, b);
  EXPECT_EQ(scenarioToYaml(b), y);
}

// ---- bad input: each class names the file and the field ----

YAML::Node paperNode() {
  return YAML::Load(readFile(kDir + "paper.yaml"));
}

std::string emit(const YAML::Node& n) {
  YAML::Emitter e;
  e << n;
  return e.c_str();
}

// the error of loading `n` as "bad.yaml"; empty when it loads
std::string errorOf(const YAML::Node& n) {
  try {
    loadScenarioString(emit(n), "bad.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

void expectError(const YAML::Node& n, const std::string& field, const std::string& what = "") {
  const std::string msg = errorOf(n);
  ASSERT_FALSE(msg.empty()) << "loaded without error; expected one at " << field;
  EXPECT_NE(msg.find("bad.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find(field + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find(what), std::string::npos) << msg;
}

TEST(ScenarioYaml, UnmodifiedPaperNodeLoads) {
  EXPECT_EQ(errorOf(paperNode()), "");
}

TEST(ScenarioYaml, MissingRequiredFieldIsNamed) {
  YAML::Node n = paperNode();
  n.remove("dt");
  expectError(n, "dt", "missing required field");
  n = paperNode();
  n["agents"][1].remove("load_share");
  expectError(n, "agents[1].load_share", "missing required field");
  n = paperNode();
  n["weights"].remove("R");
  expectError(n, "weights.R", "missing");
}

TEST(ScenarioYaml, UnknownFieldIsRejectedNotIgnored) {
  YAML::Node n = paperNode();
  n["agents"][2]["lod_share"] = 0.2;
  expectError(n, "agents[2].lod_share", "unknown field");
  n = paperNode();
  n["agents"][0]["robot"]["l3"] = 1.0;
  expectError(n, "agents[0].robot.l3", "unknown field");
  n = paperNode();
  n["solver"]["tolerence"] = 1e-6;
  expectError(n, "solver.tolerence", "unknown field");
  // a misspelt required field is reported as the typo, not as the missing field
  n = paperNode();
  n["agents"][1]["lod_share"] = n["agents"][1]["load_share"];
  n["agents"][1].remove("load_share");
  expectError(n, "agents[1].lod_share", "unknown field");
}

// Problem 1's joint input bounds: limits.tau_max and limits.dtau_max, one for every joint or
// one per joint, onto the robot's joints; the effective scenario writes them back
TEST(ScenarioYaml, JointInputBoundsReachTheRobotsAndRoundTrip) {
  YAML::Node n = paperNode();
  n["agents"][0]["limits"]["tau_max"] = 12.5;
  YAML::Node per = YAML::Load("[.inf, .inf, 20, 15]");
  n["agents"][1]["limits"]["tau_max"] = per;
  n["agents"][1]["limits"]["dtau_max"] = 50;
  const Scenario sc = loadScenarioString(emit(n), "torque.yaml");
  for (const Joint& j : sc.team().robots[0].joints) {
    EXPECT_EQ(j.effort_limit, 12.5);
    EXPECT_TRUE(std::isinf(j.effort_rate_limit));
  }
  const std::vector<Joint>& j1 = sc.team().robots[1].joints;
  EXPECT_TRUE(std::isinf(j1[0].effort_limit));
  EXPECT_EQ(j1[2].effort_limit, 20.0);
  EXPECT_EQ(j1[3].effort_limit, 15.0);
  EXPECT_EQ(j1[1].effort_rate_limit, 50.0);
  for (const Joint& j : sc.team().robots[2].joints) EXPECT_TRUE(std::isinf(j.effort_limit));
  const Scenario again = loadScenarioString(scenarioToYaml(sc), "again.yaml");
  for (int i = 0; i < 3; ++i)
    test::expectSameRobot(sc.team().robots[static_cast<std::size_t>(i)],
                          again.team().robots[static_cast<std::size_t>(i)]);
  n = paperNode();
  n["agents"][2]["limits"]["tau_max"] = YAML::Load("[1, 2, 3]");
  expectError(n, "agents[2].limits.tau_max", "4 entries (one per joint) or one expected");
  n = paperNode();
  n["agents"][0]["limits"]["dtau_max"] = -3;
  expectError(n, "agents[0].limits.dtau_max", "positive number");
  n = paperNode();
  n["agents"][0]["limits"]["dtau_max"] = YAML::Load("[1, 0, 3, 4]");
  expectError(n, "agents[0].limits.dtau_max[1]", "positive number");
}

// a grasp derived from q and object.start is range-checked as a given one (fuzz_scenario: the
// effective scenario, which writes the derived grasp out, did not load again)
TEST(ScenarioYaml, DerivedGraspOutOfRangeIsRejected) {
  YAML::Node n = paperNode();
  n["agents"][0].remove("grasp");
  n["object"]["start"][1] = 400.0;
  expectError(n, "agents[0].q", "the grasp derived from q and object.start");
}

TEST(ScenarioYaml, WrongTypeIsNamed) {
  YAML::Node n = paperNode();
  n["horizon"] = "five";
  expectError(n, "horizon", "number expected");
  n = paperNode();
  n["horizon"] = 2.5;
  expectError(n, "horizon", "integer expected");
  n = paperNode();
  n["agents"][0]["q"] = "up";
  expectError(n, "agents[0].q", "list of numbers expected");
  n = paperNode();
  n["agents"][1]["robot"]["type"] = "hexapod";
  expectError(n, "agents[1].robot.type",
              "planar_mobile_manipulator, floating_base_manipulator, chain or urdf");
  n = paperNode();
  n["controller"]["terminal"] = "maybe";
  expectError(n, "controller.terminal", "hard, soft or off");
  n = paperNode();
  n["obstacles"][0]["center"] = YAML::Load("[1, 2]");
  expectError(n, "obstacles[0].center", "3 numbers expected");
}

TEST(ScenarioYaml, NonFiniteNumbersAreRejected) {
  YAML::Node n = paperNode();
  n["object"]["mass"] = ".nan";
  expectError(n, "object.mass", "NaN");
  n = paperNode();
  n["agents"][1]["q"][2] = ".inf";
  expectError(n, "agents[1].q[2]", "infinity");
  n = paperNode();
  n["weights"]["Q"] = "nan";
  expectError(n, "weights.Q", "NaN");
}

TEST(ScenarioYaml, WeightsMustBePositiveDefinite) {
  YAML::Node n = paperNode();
  n["weights"]["R"] = YAML::Load("[0.5, 0.5, 0, 0.5]");
  expectError(n, "weights.R[2]", "positive definite");
  n = paperNode();
  n["weights"]["Q"] = -1;
  expectError(n, "weights.Q[0]", "positive definite");
  n = paperNode();
  n["weights"]["P"] = YAML::Load("[1, 1, 1]");
  expectError(n, "weights.P", "8 numbers");
}

TEST(ScenarioYaml, LoadSharesMustBePositiveAndSumToOne) {
  YAML::Node n = paperNode();
  n["agents"][2]["load_share"] = 0.3;
  expectError(n, "agents[*].load_share", "sum to 1.1");
  n = paperNode();
  n["agents"][1]["load_share"] = -0.5;
  expectError(n, "agents[1].load_share", "(0, 1]");
}

TEST(ScenarioYaml, DisagreeingGraspIsReportedWithTheDiscrepancy) {
  YAML::Node n = paperNode();
  n["agents"][1]["grasp"]["p_EO"] = YAML::Load("[0.1, 0, 0.5]");
  expectError(n, "agents[1].grasp", "discrepancy 0.1");
  n = paperNode();
  n["agents"][2]["q"][3] = "-pi/4 + 0.01";
  expectError(n, "agents[2].grasp", "discrepancy");
}

TEST(ScenarioYaml, StartInsideAnObstacleIsRejected) {
  YAML::Node n = paperNode();
  n["obstacles"][0]["center"] = YAML::Load("[0, -2.2, 0.9]");  // on the plate
  expectError(n, "obstacles[0]", "object (plate) starts inside");
  n = paperNode();
  n["obstacles"][0]["center"] = YAML::Load("[0.5, 0, 0.1]");  // on agent 1's base
  expectError(n, "obstacles[0]", "agents[0] (agent1) starts inside");
}

TEST(ScenarioYaml, OverlappingAgentsAreRejected) {
  YAML::Node n = paperNode();
  n["agents"][2] = YAML::Clone(n["agents"][1]);  // agent 3 in agent 2's place, same grasp
  n["agents"][2]["name"] = "agent3";
  n["agents"][1]["load_share"] = 0.35;
  n["agents"][2]["load_share"] = 0.35;
  expectError(n, "agents[2]", "overlaps agents[1]");
}

TEST(ScenarioYaml, AgentCountOutsideTwoToSixteenIsRejected) {
  YAML::Node n = paperNode();
  YAML::Node one;
  one.push_back(n["agents"][0]);
  n["agents"] = one;
  expectError(n, "agents", "between 2 and 16 agents expected, got 1");
  n = paperNode();
  YAML::Node many;
  for (int i = 0; i < kMaxAgents + 1; ++i) {
    YAML::Node a = YAML::Clone(paperNode()["agents"][static_cast<std::size_t>(i % 3)]);
    a["name"] = std::to_string(i) + "th";
    many.push_back(a);
  }
  n["agents"] = many;
  expectError(n, "agents", "got 17");
}

TEST(ScenarioYaml, TimingIsChecked) {
  YAML::Node n = paperNode();
  n["horizon"] = 0;
  expectError(n, "horizon", "at least 1");
  n = paperNode();
  n["plant_dt"] = 0.003;
  expectError(n, "plant_dt", "whole multiple");
  n = paperNode();
  n["dt"] = 0;
  expectError(n, "dt", "positive");
}

TEST(ScenarioYaml, FailedInverseKinematicsIsReported) {
  YAML::Node n = paperNode();
  n["agents"][0].remove("q");
  n["object"]["start"][2] = 5.0;  // far above every arm's reach
  expectError(n, "agents[0].q", "inverse kinematics");
}

TEST(ScenarioYaml, SingularStartIsRejected) {
  YAML::Node n = paperNode();
  n["agents"][0].remove("grasp");                           // consistent by construction
  n["agents"][0]["q"] = YAML::Load("[0.5, 0, 0.05, 0.7]");  // |det(J J^T)| = sin^2(0.05)
  expectError(n, "agents[0].q", "singular");
}

TEST(ScenarioYaml, UnreachableGoalIsRejected) {
  YAML::Node n = paperNode();
  n["object"]["goal"][2] = 5.0;
  expectError(n, "object.goal", "cannot reach the goal");
}

TEST(ScenarioYaml, MissingFileAndSyntaxErrorsNameTheFile) {
  try {
    loadScenarioFile("/no/such/dir/scenario.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/dir/scenario.yaml"), std::string::npos);
  }
  try {
    loadScenarioString("name: [unclosed\n", "broken.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.yaml:"), std::string::npos) << e.what();
  }
}

TEST(ScenarioYaml, NumbersAcceptExpressions) {
  YAML::Node n = paperNode();
  n["agents"][0]["q"] = YAML::Load("[0.5, 0, pi/4, 2*pi/8]");
  const Scenario s = loadScenarioString(emit(n), "expr.yaml");
  EXPECT_EQ(s.q0()[0](3), std::numbers::pi / 4);
  EXPECT_EQ(s.obstacles()[0].semi_axes(0), std::sqrt(0.2));
}

// ---- derivations ----

TEST(ScenarioYaml, StartConfigurationsComeFromInverseKinematicsWhenLeftOut) {
  YAML::Node n = paperNode();
  for (std::size_t i = 0; i < 3; ++i) n["agents"][i].remove("q");
  const Scenario s = loadScenarioString(emit(n), "ik.yaml");
  const Scenario ref = paperScenario();
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_FALSE(s.spec().agents[i].q.has_value());
    EXPECT_LT((s.q0()[i] - ref.q0()[i]).norm(), 1e-9) << i;
  }
}

TEST(ScenarioYaml, GraspIsDerivedFromTheStartConfigurationWhenLeftOut) {
  YAML::Node n = paperNode();
  n["agents"][2].remove("grasp");
  const Scenario s = loadScenarioString(emit(n), "grasp.yaml");
  const Scenario ref = paperScenario();
  EXPECT_LT((s.team().grasps[2].p_EO - ref.team().grasps[2].p_EO).norm(), 1e-12);
  EXPECT_LT((s.team().grasps[2].R_EO - ref.team().grasps[2].R_EO).norm(), 1e-12);
  n["agents"][2].remove("q");
  expectError(n, "agents[2]", "give q, grasp or both");
}

double graspViolation(const Scenario& s) {
  TeamData td(s.team());
  return teamGraspViolation(s.team(), td, teamState(s.team(), s.q0())).pose;
}

TEST(ScenarioYaml, ShippedExtraScenariosHaveConsistentGrasps) {
  const Scenario four = loadScenarioFile(kDir + "four_agents.yaml");
  EXPECT_EQ(four.team().agents(), 4);
  EXPECT_EQ(four.obstacles().size(), 1u);
  EXPECT_LT(graspViolation(four), 1e-9);
  EXPECT_EQ(four.settingsOf(0).num_other_volumes, 9);
  EXPECT_EQ(four.settingsOf(0).num_attached_volumes, 9);
  EXPECT_EQ(four.settingsOf(0).follower_arm_speed_limits.size(), 3u);
  for (int i = 1; i < 4; ++i) EXPECT_EQ(four.settingsOf(i).role, AgentRole::kFollower);
  const Scenario two = loadScenarioFile(kDir + "two_obstacles.yaml");
  EXPECT_EQ(two.team().agents(), 3);
  EXPECT_EQ(two.obstacles().size(), 2u);
  EXPECT_LT(graspViolation(two), 1e-9);
  EXPECT_EQ(two.settingsOf(0).num_obstacles, 2);
}

// two aerial manipulators with different arms: the constraint counts differ per agent
TEST(ScenarioYaml, ConstraintCountsFollowMixedRobots) {
  const std::string yaml = R"(
name: mixed
dt: 0.1
horizon: 3
duration: 5
object:
  mass: 0.4
  size: [0.8, 0.3, 0.05]
  volume: {semi_axes: [0.5, 0.25, 0.1]}
  task: [vx, vy, vz, wx, wy, wz]
  start: [0, 0, 1, 0, 0, 0]
  goal: [1, 0, 1, 0, 0, 0]
agents:
  - robot: {type: floating_base_manipulator, arm: default_aerial}
    load_share: 0.5
    limits: {u_max: 20}
    q: [-1.2, 0, 1.6, 0, 0, 0, 0, 0.3, 0.3]
  - robot:
      type: floating_base_manipulator
      arm:
        - {axis: [0, 1, 0], origin: {p: [0, 0, -0.15], R: {axis: [1, 0, 0], angle: pi}}, length: 0.4}
        - {axis: [0, 1, 0], origin: {p: [0, 0, 0.4]}, length: 0.3}
    load_share: 0.5
    limits: {u_max: 20}
    q: [1.2, 0, 1.7, 0, 0, 0, 0.4, 0.4]
weights: {Q: 1, R: 0.1, P: 1, track: 100}
)";
  const Scenario s = loadScenarioString(yaml, "mixed.yaml");
  EXPECT_EQ(s.team().robots[0].nq(), 9);
  EXPECT_EQ(s.team().robots[1].nq(), 8);
  EXPECT_EQ(s.settingsOf(0).num_other_volumes, 3);  // base + 2 arm links
  EXPECT_EQ(s.settingsOf(1).num_other_volumes, 4);  // base + 3 arm links
  EXPECT_EQ(s.settingsOf(0).num_attached_volumes, 3);
  EXPECT_EQ(s.settingsOf(0).follower_arm_speed_limits.size(), 1u);
  EXPECT_EQ(s.settingsOf(1).num_attached_volumes, 0);
  EXPECT_LT(graspViolation(s), 1e-9);
  // round trip of a scenario with derived grasps and defaults
  const Scenario b = loadScenarioString(scenarioToYaml(s), "effective.yaml");
  expectSameScenario(s, b);
}

// ---- the plant section ----

TEST(ScenarioYaml, PlantSectionIsReadAndRoundTrips) {
  YAML::Node n = paperNode();
  EXPECT_EQ(loadScenarioString(emit(n), "p.yaml").spec().plant.type, "rk4");  // the default
  n["plant"]["type"] = "mujoco";
  n["plant"]["weld"]["solref"] = YAML::Load("[0.004, 0.9]");
  n["plant"]["weld"]["solimp"] = YAML::Load("[0.95, 0.999, 0.002]");
  n["plant"]["joint_damping"] = 0.05;
  n["plant"]["joint_friction"] = 0.01;
  n["plant"]["mismatch"]["mass_scale"] = 1.2;
  n["plant"]["mismatch"]["inertia_scale"] = 0.8;
  n["plant"]["mismatch"]["range"] = 0.1;
  n["plant"]["noise"]["q"] = 1e-4;
  n["plant"]["noise"]["qd"] = 2e-4;
  n["plant"]["seed"] = 7;
  const Scenario a = loadScenarioString(emit(n), "p.yaml");
  const PlantSpec& p = a.spec().plant;
  EXPECT_EQ(p.type, "mujoco");
  EXPECT_EQ(p.weld_solref, Eigen::Vector2d(0.004, 0.9));
  EXPECT_EQ(p.weld_solimp, Eigen::Vector3d(0.95, 0.999, 0.002));
  EXPECT_EQ(p.joint_damping, 0.05);
  EXPECT_EQ(p.joint_friction, 0.01);
  EXPECT_EQ(p.mismatch.mass_scale, 1.2);
  EXPECT_EQ(p.mismatch.inertia_scale, 0.8);
  EXPECT_EQ(p.mismatch.range, 0.1);
  EXPECT_EQ(p.noise_q, 1e-4);
  EXPECT_EQ(p.noise_qd, 2e-4);
  EXPECT_EQ(p.seed, 7u);
  EXPECT_EQ(p.mismatch.seed, 7u);
  const std::string y = scenarioToYaml(a);
  const Scenario b = loadScenarioString(y, "effective.yaml");
  EXPECT_EQ(scenarioToYaml(b), y);
  EXPECT_EQ(b.spec().plant.mismatch.inertia_scale, 0.8);
  EXPECT_EQ(b.spec().plant.seed, 7u);
}

// controller.recovery and recovery_penalty (on, 1e3 by default) reach every agent's settings
// and round-trip through the effective YAML; a non-positive penalty is rejected
TEST(ScenarioYaml, RecoverySettingsAreReadAndRoundTrip) {
  YAML::Node n = paperNode();
  const Scenario d = loadScenarioString(emit(n), "p.yaml");
  EXPECT_FALSE(d.spec().controller.recovery);  // opt-in
  for (int i = 0; i < d.team().agents(); ++i) {
    EXPECT_FALSE(d.settingsOf(i).recovery);
    EXPECT_EQ(d.settingsOf(i).recovery_penalty, 1e3);
  }
  n["controller"]["recovery"] = true;
  n["controller"]["recovery_penalty"] = 50;
  const Scenario a = loadScenarioString(emit(n), "p.yaml");
  for (int i = 0; i < a.team().agents(); ++i) {
    EXPECT_TRUE(a.settingsOf(i).recovery);
    EXPECT_EQ(a.settingsOf(i).recovery_penalty, 50.0);
  }
  const std::string y = scenarioToYaml(a);
  const Scenario b = loadScenarioString(y, "effective.yaml");
  EXPECT_EQ(scenarioToYaml(b), y);
  EXPECT_TRUE(b.spec().controller.recovery);
  EXPECT_EQ(b.spec().controller.recovery_penalty, 50.0);
  n["controller"]["recovery_penalty"] = 0;
  expectError(n, "controller.recovery_penalty", "");
}

TEST(ScenarioYaml, BadPlantSectionIsNamed) {
  auto with = [](const char* key, const char* yaml) {
    YAML::Node n = paperNode();
    n["plant"][key] = YAML::Load(yaml);
    return n;
  };
  expectError(with("type", "bullet"), "plant.type", "rk4 or mujoco expected, got 'bullet'");
  expectError(with("weld", "{solref: [0.002]}"), "plant.weld.solref", "2 numbers expected");
  expectError(with("weld", "{solref: [-0.002, 1]}"), "plant.weld.solref", "both positive");
  expectError(with("weld", "{solimp: [0.9, 1.5, 0.001]}"), "plant.weld.solimp", "(0, 1)");
  expectError(with("joint_damping", "-1"), "plant.joint_damping", "non-negative");
  expectError(with("joint_friction", "0.1"), "plant.joint_friction", "needs type mujoco");
  expectError(with("mismatch", "{mass_scale: 0}"), "plant.mismatch.mass_scale", "positive");
  expectError(with("mismatch", "{range: 1.5}"), "plant.mismatch.range", "[0, 1)");
  expectError(with("mismatch", "{mass: 1.2}"), "plant.mismatch.mass", "unknown field");
  expectError(with("noise", "{q: -1}"), "plant.noise.q", "non-negative");
  expectError(with("seed", "1.5"), "plant.seed", "integer expected");
  expectError(with("timestep", "0.001"), "plant.timestep", "unknown field");
  expectError(with("mujoco_timestep", "0"), "plant.mujoco_timestep", "positive");
  expectError(with("mujoco_timestep", "fast"), "plant.mujoco_timestep", "number");
}

// ---- limits: depth, size, counts, ranges (issues 16, 17) ----

std::string errorOfText(const std::string& text) {
  try {
    loadScenarioString(text, "bad.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

// the paper file with the line `key: ...` (at the top level) replaced by `key: value`
std::string paperWith(const std::string& key, const std::string& value) {
  std::istringstream in(readFile(kDir + "paper.yaml"));
  std::string out, line;
  bool found = false;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) == 0) {
      line = key + ": " + value;
      found = true;
    }
    out += line + "\n";
  }
  EXPECT_TRUE(found) << key;
  return out;
}

TEST(ScenarioYaml, DeeplyNestedNumberIsRejectedWithoutRecursing) {
  // the fuzzer's crashers: ~100 kB of parentheses or signs in a number field
  for (const std::string& v :
       {std::string(100000, '(') + "1" + std::string(100000, ')'), std::string(100000, '(') + "1",
        "\"" + std::string(100000, '-') + "1\"", std::string(100000, '+') + "1"}) {
    const std::string msg = errorOfText(paperWith("dt", v));
    EXPECT_NE(msg.find("bad.yaml:"), std::string::npos) << msg.substr(0, 200);
    EXPECT_NE(msg.find("dt:"), std::string::npos) << msg.substr(0, 200);
    EXPECT_NE(msg.find("at most 256 characters"), std::string::npos) << msg.substr(0, 200);
  }
  // short but deep: the depth limit, not the length limit
  std::string deep = std::string(40, '(') + "1" + std::string(40, ')');
  EXPECT_NE(errorOfText(paperWith("dt", deep)).find("nested deeper than 32"), std::string::npos);
  EXPECT_NE(errorOfText(paperWith("dt", "\"" + std::string(40, '-') + "0.1\""))
                .find("nested deeper than 32"),
            std::string::npos);
  double v = 0.0;
  EXPECT_EQ(evaluateScenarioNumber(std::string(20, '(') + "0.1" + std::string(20, ')'), v), "");
  EXPECT_EQ(v, 0.1);
  EXPECT_EQ(evaluateScenarioNumber("--+-0.5", v), "");
  EXPECT_EQ(v, -0.5);
  EXPECT_EQ(evaluateScenarioNumber("-sqrt(4) * -2", v), "");
  EXPECT_EQ(v, 4.0);
}

TEST(ScenarioYaml, DeepYamlNestingIsRejectedWithAClearMessage) {
  for (int depth : {40, 600, 100000}) {
    const std::string flow = std::string(static_cast<std::size_t>(depth), '[') + "1" +
                             std::string(static_cast<std::size_t>(depth), ']');
    const std::string msg = errorOfText(paperWith("gravity", flow));
    EXPECT_NE(msg.find("bad.yaml:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("YAML nesting too deep"), std::string::npos) << msg;
  }
  std::string block = "name: x\ndt:\n";
  for (int k = 0; k < 300; ++k) block += std::string(static_cast<std::size_t>(k + 1), ' ') + "a:\n";
  EXPECT_NE(errorOfText(block).find("YAML nesting too deep"), std::string::npos);
  std::string dashes;
  for (int k = 0; k < 200; ++k) dashes += "- ";
  EXPECT_NE(errorOfText(paperWith("dt", "\n" + dashes + "1")).find("YAML nesting too deep"),
            std::string::npos);
  // brackets inside quotes and comments do not count
  std::string quoted = readFile(kDir + "paper.yaml");
  const std::string plate = "  name: plate";
  ASSERT_NE(quoted.find(plate), std::string::npos);
  quoted.replace(quoted.find(plate), plate.size(),
                 "  name: \"" + std::string(100, '[') + "\"  # " + std::string(100, '{'));
  EXPECT_EQ(errorOfText(quoted), "");
}

TEST(ScenarioYaml, FileSizeAndFileKindAreCheckedInTheLoader) {
  const std::string dir = testing::TempDir();
  try {
    loadScenarioFile(dir);
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
  try {
    loadScenarioFile("/dev/null");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
  const std::string big = dir + "/cotrans_big_scenario.yaml";
  {
    std::ofstream f(big);
    f << readFile(kDir + "paper.yaml") << std::string(kMaxScenarioBytes, '#') << "\n";
  }
  try {
    loadScenarioFile(big);
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find(big + ": the file is"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bytes"), std::string::npos) << e.what();
  }
  std::remove(big.c_str());
  EXPECT_NE(errorOfText(std::string(kMaxScenarioBytes + 1, ' ')).find("bad.yaml: the scenario is"),
            std::string::npos);
}

TEST(ScenarioYaml, CountsAreBounded) {
  YAML::Node n = paperNode();
  n["controller"]["substeps"] = 1000000000;
  expectError(n, "controller.substeps", "integer in [1, 100]");
  n = paperNode();
  n["horizon"] = 100000;
  expectError(n, "horizon", "at most 200");
  n = paperNode();
  n["duration"] = 1e9;
  expectError(n, "duration", "");
  n = paperNode();
  n["duration"] = 50000;  // 5e5 samples at dt = 0.1
  expectError(n, "duration", "sampling instants");
  n = paperNode();
  n["plant_dt"] = 2e-6;  // 5e4 plant steps per sampling period
  expectError(n, "plant_dt", "plant steps");
  n = paperNode();
  YAML::Node obstacles(YAML::NodeType::Sequence);
  for (int j = 0; j < 2000; ++j) {  // (20000 would be over the 1 MiB file limit)
    YAML::Node o;
    o["center"] = YAML::Load("[100, 100, 100]");
    o["radius"] = 0.1;
    obstacles.push_back(o);
  }
  n["obstacles"] = obstacles;
  expectError(n, "obstacles", "at most 32 obstacles");
  n = paperNode();
  n["solver"]["max_iterations"] = 100000000;
  expectError(n, "solver.max_iterations", "");
}

TEST(ScenarioYaml, PhysicallyMeaninglessValuesAreRejected) {
  YAML::Node n = paperNode();
  n["agents"][0]["robot"]["base_size"] = YAML::Load("[-0.4, 0.6, 0.2]");
  expectError(n, "agents[0].robot.base_size[0]", "value in [");
  n = paperNode();
  n["agents"][1]["robot"]["base_volume"] = YAML::Load("[0.2, 0, 0.1]");
  expectError(n, "agents[1].robot.base_volume[1]", "");
  n = paperNode();
  n["solver"]["print_level"] = -5;
  expectError(n, "solver.print_level", "[0, 12]");
  n = paperNode();
  n["weights"]["Q"] = 1e300;
  expectError(n, "weights.Q[0]", "");
  n = paperNode();
  n["gravity"] = YAML::Load("[0, 0, 1e308]");
  expectError(n, "gravity[2]", "m/s^2");
  n = paperNode();
  n["object"]["mass"] = 1e300;
  n["object"].remove("size");
  n["object"]["inertia"] = YAML::Load("[1, 1, 1]");
  expectError(n, "object.mass", "kg");
  n = paperNode();
  n["obstacles"][0]["center"] = YAML::Load("[1e300, 0, 0]");
  expectError(n, "obstacles[0].center[0]", "");
  n = paperNode();
  n["object"]["inertia"] = YAML::Load("[0.01, 0.01, 1]");  // no rigid body: 0.01 + 0.01 < 1
  expectError(n, "object.inertia", "triangle inequality");
  n = paperNode();
  n["agents"][0]["limits"]["u_max"] = 1e300;
  expectError(n, "agents[0].limits.u_max[0]", "");
  n = paperNode();
  n["epsilons"]["clearance"] = 1e300;
  expectError(n, "epsilons.clearance", "");
}

YAML::Node aerialNode() {
  return YAML::Load(readFile(kDir + "aerial.yaml"));
}

TEST(ScenarioYaml, FloatingBaseRangesAreChecked) {
  EXPECT_EQ(errorOf(aerialNode()), "");
  YAML::Node n = aerialNode();
  n["agents"][0]["robot"]["theta_limit"] = 100;
  expectError(n, "agents[0].robot.theta_limit", "(0, pi/2)");
  n = aerialNode();
  n["agents"][0]["robot"]["base_inertia"] = YAML::Load("[0, 0, 0]");
  expectError(n, "agents[0].robot.base_inertia", "positive definite");
  n = aerialNode();
  n["agents"][1]["robot"]["base_mass"] = 1e300;
  expectError(n, "agents[1].robot.base_mass", "kg");
  n = aerialNode();
  YAML::Node arm(YAML::NodeType::Sequence);
  for (int k = 0; k < 7; ++k) arm.push_back(YAML::Load("{axis: [0, 0, 1], length: 0.2}"));
  n["agents"][0]["robot"]["arm"] = arm;
  expectError(n, "agents[0].robot.arm", "at most 6 arm joints");
}

// buoyancy (docs/scenario-format.md, "fluid.density", "base_buoyancy"): the fluid reaches every
// robot, the volumes their links; bad values are named
TEST(ScenarioYaml, FluidAndBuoyancyReachTheRobotsAndBadValuesAreNamed) {
  const Scenario sc = loadScenarioFile(kDir + "underwater_pair.yaml");
  for (const RobotModel& r : sc.team().robots) {
    EXPECT_EQ(r.fluid_density, 1025.0) << r.name;
    EXPECT_EQ(r.links[5].buoyancy_volume, 0.0316) << r.name;
    EXPECT_EQ(r.links[5].buoyancy_center, Eigen::Vector3d(0, 0, 0.1)) << r.name;
    EXPECT_EQ(r.links[7].buoyancy_volume, 0.00117) << r.name;
  }
  YAML::Node n = aerialNode();
  n["fluid"] = YAML::Load("{density: 1e9}");
  expectError(n, "fluid.density", "kg/m^3");
  n = aerialNode();
  n["fluid"] = YAML::Load("{density: -1}");
  expectError(n, "fluid.density", "");
  n = aerialNode();
  n["fluid"] = YAML::Load("{rho: 1000}");
  expectError(n, "fluid.rho", "unknown field");
  n = aerialNode();
  n["agents"][0]["robot"]["base_buoyancy"] = YAML::Load("{volume: -0.1}");
  expectError(n, "agents[0].robot.base_buoyancy.volume", "non-negative");
  n = aerialNode();
  n["agents"][1]["robot"]["base_buoyancy"] = YAML::Load("{volume: 100}");
  expectError(n, "agents[1].robot.base_buoyancy.volume", "m^3");
  n = aerialNode();
  n["agents"][0]["robot"]["base_buoyancy"] = YAML::Load("{volume: 0.01, center: [0, .nan, 0]}");
  expectError(n, "agents[0].robot.base_buoyancy.center[1]", "NaN");
}

// ---- robots as chains (type: chain) ----

// a chain robot is written in full and read back to the same scenario and the same text
TEST(ScenarioYaml, ChainRobotRoundTrips) {
  const Scenario a = loadScenarioFile(kDir + "chain_arms.yaml");
  for (const AgentSpec& ag : a.spec().agents) EXPECT_EQ(ag.type, RobotType::kChain) << ag.name;
  const std::string y = scenarioToYaml(a);
  EXPECT_NE(y.find("type: chain"), std::string::npos);
  const Scenario b = loadScenarioString(y, "effective.yaml");
  expectSameScenario(a, b);
  EXPECT_EQ(scenarioToYaml(b), y);
}

// the presets are shortcuts of the chain description: the paper's and the aerial team written
// as chains build the same robots (every field), grasps, start and settings
TEST(ScenarioYaml, PresetsExpandedToChainsBuildTheSameScenario) {
  for (const char* f : {"paper.yaml", "aerial.yaml", "four_agents.yaml", "underwater_pair.yaml",
                        "aerial_team.yaml", "mixed_team.yaml"}) {
    SCOPED_TRACE(f);
    const Scenario a = loadScenarioFile(kDir + f);
    const std::string y = scenarioToYaml(a, YamlOptions{.expand_robots = true});
    EXPECT_EQ(y.find("planar_mobile_manipulator"), std::string::npos);
    EXPECT_EQ(y.find("floating_base_manipulator"), std::string::npos);
    const Scenario b = loadScenarioString(y, "expanded.yaml");
    for (const AgentSpec& ag : b.spec().agents) EXPECT_EQ(ag.type, RobotType::kChain) << ag.name;
    expectSameScenario(a, b);
    // expanding twice changes nothing
    EXPECT_EQ(scenarioToYaml(b, YamlOptions{.expand_robots = true}), y);
    EXPECT_EQ(scenarioToYaml(b), y);
  }
}

// the shipped chain example is the paper team written as chains by hand
TEST(ScenarioYaml, ShippedChainExampleIsThePaperTeam) {
  const Scenario paper = paperScenario();
  const Scenario chains = loadScenarioFile(kDir + "chain_arms.yaml");
  ASSERT_EQ(chains.team().agents(), paper.team().agents());
  for (std::size_t i = 0; i < paper.team().robots.size(); ++i) {
    expectSameRobot(chains.team().robots[i], paper.team().robots[i]);
    EXPECT_EQ(chains.q0()[i], paper.q0()[i]) << i;
  }
}

YAML::Node chainNode() {
  return YAML::Load(scenarioToYaml(paperScenario(), YamlOptions{.expand_robots = true}));
}

TEST(ScenarioYaml, ExpandedPaperNodeLoads) {
  EXPECT_EQ(errorOf(chainNode()), "");
}

TEST(ScenarioYaml, BadChainFieldsAreNamed) {
  const std::string r0 = "agents[0].robot";
  YAML::Node n = chainNode();
  n["agents"][0]["robot"]["joints"][2]["type"] = "helical";
  expectError(n, r0 + ".joints[2].type", "revolute or prismatic expected");
  n = chainNode();
  n["agents"][0]["robot"]["joints"][2]["axis"] = YAML::Load("[0, 1, 1]");
  expectError(n, r0 + ".joints[2].axis", "unit vector expected");
  n = chainNode();
  n["agents"][0]["robot"]["joints"][1]["link"]["mass"] = -2.0;
  expectError(n, r0 + ".joints[1].link.mass", "non-negative number expected");
  n = chainNode();
  n["agents"][0]["robot"]["joints"][1]["link"]["inertia"] = YAML::Load("[0.1, 0.1, 0.3]");
  expectError(n, r0 + ".joints[1].link.inertia", "triangle inequality");
  n = chainNode();
  n["agents"][0]["robot"]["joints"][1]["link"]["inertia"] =
      YAML::Load("[[0.1, 0.05, 0], [0, 0.1, 0], [0, 0, 0.1]]");
  expectError(n, r0 + ".joints[1].link.inertia", "symmetric");
  n = chainNode();
  n["agents"][0]["robot"]["joints"][0]["link"]["inertia"] = YAML::Load("[0.1, 0.1, 0.1]");
  expectError(n, r0 + ".joints[0].link.inertia", "massless link");
  n = chainNode();
  n["agents"][1]["robot"].remove("ee");
  expectError(n, "agents[1].robot.ee", "missing required field");
  n = chainNode();
  n["agents"][0]["robot"]["joints"][3]["lenght"] = 1.0;
  expectError(n, r0 + ".joints[3].lenght", "unknown field");
  n = chainNode();
  n["agents"][0]["robot"]["joints"][3]["name"] = "a1";
  expectError(n, r0 + ".joints[3].name", "also the name of joints[2]");
  n = chainNode();
  n["agents"][0]["robot"]["arm_joints"] = YAML::Load("[a1, a3]");
  expectError(n, r0 + ".arm_joints[1]", "the name of a joint");
  n = chainNode();
  n["agents"][0]["robot"]["joints"][2]["velocity_limit"] = 0.0;
  expectError(n, r0 + ".joints[2].velocity_limit", "positive number expected");
  n = chainNode();
  n["agents"][0]["robot"]["joints"][2]["limits"] = YAML::Load("[1, -1]");
  expectError(n, r0 + ".joints[2].limits", "lower < upper");
  n = chainNode();
  n["agents"][0]["robot"]["joints"][3]["link"]["volumes"][0]["semi_axes"] =
      YAML::Load("[0.1, 0, 0.6]");
  expectError(n, r0 + ".joints[3].link.volumes[0].semi_axes[1]", "positive semi-axis");
}

TEST(ScenarioYaml, ChainJointCountIsBoundedByMaxJoints) {
  YAML::Node n = chainNode();
  YAML::Node joints = n["agents"][0]["robot"]["joints"];
  for (int k = 0; joints.size() <= static_cast<std::size_t>(kMaxJoints); ++k) {
    YAML::Node j = YAML::Clone(joints[3]);
    j["name"] = "extra" + std::to_string(k);
    joints.push_back(j);
  }
  expectError(n, "agents[0].robot.joints", "at most " + std::to_string(kMaxJoints) + " joints");
}

// the rows of [v; omega] a chain moves in must be in its task; a task other than the object's
// is named too
TEST(ScenarioYaml, ChainTaskIsCheckedAgainstItsMotionAndTheObject) {
  YAML::Node n = chainNode();
  n["agents"][2]["robot"]["task"] = YAML::Load("[vx, vy, vz]");
  expectError(n, "agents[2].robot", "task: component 3 of [v; omega] is left out");
  n = chainNode();
  n["agents"][2]["robot"]["task"] = YAML::Load("[vx, vy, vz, wx, wy]");
  expectError(n, "agents[2].robot.task", "differs from object.task");
  // no task: the object's
  n = chainNode();
  n["agents"][2]["robot"].remove("task");
  EXPECT_EQ(errorOf(n), "");
}

// every input in tests/data/fuzz-regressions (the fuzzers' and the issues' crashers) is rejected
// with a ScenarioError naming the file, never a crash
TEST(ScenarioYaml, FuzzRegressionsAreRejectedCleanly) {
  const std::filesystem::path dir = COTRANS_SOURCE_DIR "/tests/data/fuzz-regressions";
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string path = entry.path().string();
    SCOPED_TRACE(path);
    ++n;
    try {
      loadScenarioFile(path);
      ADD_FAILURE() << "loaded";
    } catch (const ScenarioError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path, 0), 0u) << e.what();
    }
  }
  EXPECT_GE(n, 4);
}

}  // namespace
}  // namespace cotrans
