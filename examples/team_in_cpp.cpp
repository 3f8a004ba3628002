// A team defined in C++ without a scenario file: two of the paper's planar mobile manipulators
// grasp a 1 m plate at its north and south edges and carry it 3 m along x, on the paper's
// weights and bounds. The description (ScenarioSpec) is plain values; buildScenario validates
// it once (a wrong value throws ScenarioError naming the field) and derives the models and each
// agent's OCP settings. Exits 0 when the object reached its goal with every hard constraint held.
#include <cmath>
#include <iostream>
#include <numbers>

#include <cotrans/sim/closed_loop.hpp>
#include <cotrans/sim/scenario.hpp>

namespace {

using cotrans::AgentSpec;
using cotrans::ScenarioSpec;

// one of the paper's robots: agent 1's arm (north side, eta = 0) or agent 2's (south, eta = pi)
AgentSpec paperRobot(const std::string& name, bool north, double x_grasp) {
  const double pi = std::numbers::pi;
  AgentSpec a;
  a.name = name;
  a.type = cotrans::RobotType::kPlanarMobileManipulator;
  a.planar.a1_lower = north ? 0.0 : -pi / 2;
  a.planar.a1_upper = north ? pi / 2 : 0.0;
  a.planar.a2_lower = -pi / 2;
  a.planar.a2_upper = pi / 2;
  a.planar.arm_speed_limit = 1.0;
  cotrans::Grasp g;
  g.p_EO = Eigen::Vector3d(x_grasp, 0.0, 0.5);
  g.R_EO = Eigen::AngleAxisd(north ? 0.0 : pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  a.grasp = g;  // no start configuration given: inverse kinematics of object.start
  a.load_share = 0.5;
  a.u_max = Eigen::VectorXd::Constant(4, 8.5);
  a.du_max = 40.0;
  return a;
}

ScenarioSpec twoAgentTeam() {
  const double pi = std::numbers::pi;
  ScenarioSpec s;
  s.name = "two_agents_in_cpp";
  s.dt = 0.1;
  s.horizon = 5;
  s.duration = 20.0;
  s.plant_dt = 0.01;
  cotrans::ObjectSpec& o = s.object;
  o.name = "plate";
  o.mass = 0.5;
  const double a = 1.0, b = 0.05, c = 1.0;  // box inertia of the 1 x 0.05 x 1 m plate
  o.inertia = Eigen::Vector3d(o.mass / 12 * (b * b + c * c), o.mass / 12 * (a * a + c * c),
                              o.mass / 12 * (a * a + b * b))
                  .asDiagonal();
  o.volume.semi_axes = Eigen::Vector3d(0.75, 0.1, 0.75);
  o.task = {cotrans::TaskComponent::kVx, cotrans::TaskComponent::kVy, cotrans::TaskComponent::kVz,
            cotrans::TaskComponent::kWx};
  const double y0 = -(1.5 + std::sqrt(2.0) / 2), z0 = 0.2 + std::sqrt(2.0) / 2;
  o.start = cotrans::VecT<double>(4);
  o.start << 0.0, y0, z0, pi / 2;
  o.goal = o.start;
  o.goal(0) = 3.0;
  s.agents = {paperRobot("north", true, -0.3), paperRobot("south", false, 0.3)};
  s.Q = Eigen::VectorXd::Constant(8, 0.5);
  s.R = Eigen::VectorXd::Constant(4, 0.5);
  s.P = Eigen::VectorXd::Constant(8, 0.5);
  s.track_weight = Eigen::VectorXd::Constant(8, 1e3);
  s.det_eps = 0.01;
  s.joint_eps = 0.05;
  s.clearance = 0.1;
  s.controller.speed_margin = 0.02;
  s.solver.max_cpu_time_s = 2.0;
  return s;
}

}  // namespace

int main() {
  try {
    const cotrans::Scenario scenario = cotrans::buildScenario(twoAgentTeam(), "team_in_cpp.cpp");
    cotrans::ClosedLoopOptions options;
    options.solver = "sqp-rti";
    const cotrans::RunResult run = cotrans::runDecentralized(scenario, options);
    const bool held = run.constraints.allHeld();
    std::cout << scenario.name() << ": " << scenario.numAgents() << " agents, converged "
              << (run.converged ? "yes" : "no");
    if (run.converged) std::cout << " (at " << run.time_to_converge_s << " s)";
    std::cout << ", every hard constraint held " << (held ? "yes" : "no") << " ("
              << run.constraints.states_checked << " plant states)\n";
    return run.converged && held ? 0 : 1;
  } catch (const cotrans::ScenarioError& e) {
    std::cerr << "invalid team: " << e.what() << "\n";
    return 2;
  }
}
