#include "check_command.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <fmt/core.h>

#include "cotrans/agent/centralized_controller.hpp"
#include "cotrans/agent/decentralized_agent.hpp"
#include "cotrans/io/files.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/model/constraints.hpp"
#include "cotrans/ocp/centralized_ocp.hpp"
#include "cotrans/sim/mujoco_plant.hpp"
#include "cotrans/solver/solver_factory.hpp"
#include "run_command.hpp"

namespace cotrans::app {

namespace {

std::string vec(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index k = 0; k < v.size(); ++k) s += fmt::format("{}{:.4f}", k ? ", " : "", v(k));
  return s + "]";
}

std::vector<WorldEllipsoid<double>> volumesAt(const RobotModel& r, const VecJ<double>& q) {
  RobotData d(r);
  return cotrans::volumesAt(r, d, q);
}

const char* typeName(RobotType t) {
  switch (t) {
    case RobotType::kPlanarMobileManipulator:
      return "planar_mobile_manipulator";
    case RobotType::kFloatingBaseManipulator:
      return "floating_base_manipulator";
    case RobotType::kChain:
      break;
  }
  return "chain";
}

// builds what `cotrans run` builds (the default, decentralized controller of every agent with the
// leader's terminal weight, and the plant); anything that would fail is a ScenarioError naming the
// field responsible. The centralized controller is built too: its failure is a warning, since
// `run` only builds it with --controller centralized.
void buildRunnable(const Scenario& sc, const std::string& path,
                   std::vector<std::string>& warnings) {
  const int N = sc.team().agents();
  // `run`'s default solver; a build without Ipopt builds them with sqp (the solver does not
  // decide whether a controller builds)
  const std::string solver = solverAvailable(RunOptions{}.solver) ? RunOptions{}.solver : "sqp";
  const std::shared_ptr<const TeamTask> task = sc.teamTask();
  for (int i = 0; i < N; ++i) {
    const std::string ap = fmt::format("agents[{}]", i);
    try {
      const DecentralizedAgent agent(task, i, makeSolver(solver, sc.solver()));
    } catch (const std::exception& e) {
      const std::string what = e.what();
      const bool lqr = i == 0 && sc.settingsOf(0).lqr_terminal_weight &&
                       (what.find("lqrTerminalWeight") != std::string::npos ||
                        what.find("terminal weight") != std::string::npos);
      throw ScenarioError(fmt::format(
          "{}: {}: `run` cannot build this agent's controller{}: {}", path,
          lqr ? "controller.lqr_terminal_weight" : ap,
          lqr ? " (the leader's LQR terminal weight; set controller.lqr_terminal_weight: false "
                "to keep weights.P)"
              : "",
          what));
    }
  }
  try {
    const std::unique_ptr<Plant> plant = makeScenarioPlant(sc);
  } catch (const std::exception& e) {
    throw ScenarioError(fmt::format("{}: plant: `run` cannot build the plant (plant.type {}): {}",
                                    path, sc.spec().plant.type, e.what()));
  }
  try {
    CentralizedController ctrl(sc.team(), sc.agents(), sc.settingsOf(0),
                               makeSolver(solver, sc.solver()), sc.agentSettings());
    if (sc.settingsOf(0).lqr_terminal_weight) {
      CentralizedOcp& ocp = ctrl.ocp();
      std::vector<VecJ<double>> qg;
      for (int i = 0; i < N; ++i) qg.push_back(goalConfiguration(sc.problem(), i));
      const Eigen::VectorXd Xg = teamState(sc.team(), qg);
      ocp.input().X0 = Xg;
      ocp.updateInputReference();
      ocp.setTerminalWeight(centralizedLqrTerminalWeight(ocp, Xg, ocp.input().U_ref));
    }
  } catch (const std::exception& e) {
    warnings.push_back(fmt::format(
        "`run --controller centralized` would fail to build its controller: {}", e.what()));
  }
}

// the goal: the object's volume and every agent's volumes at its goal configuration (inverse
// kinematics) against the obstacles, and the agents against each other. A collision there is a
// warning: the controllers stop short of it (the goal is not reached), the start is unaffected.
void checkGoal(const Scenario& sc, std::vector<std::string>& warnings) {
  const TeamModel& team = sc.team();
  const ObjectModel& obj = team.object;
  const int N = team.agents();
  const double clearance = sc.settingsOf(0).clearance;
  std::vector<WorldEllipsoid<double>> obstacles;
  for (const Ellipsoid& o : sc.obstacles()) obstacles.push_back(toWorld<double>(o));
  Eigen::Vector3d p_O;
  Eigen::Matrix3d R_O;
  poseFromObjectCoordinates(obj, sc.x_des(), Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(),
                            p_O, R_O);
  const WorldEllipsoid<double> ov = objectVolume<double>(obj, p_O, R_O);
  auto judge = [&](double sigma, const std::string& who, const std::string& what) {
    if (!(sigma > 0.0))
      warnings.push_back(fmt::format(
          "object.goal: at the goal {} is inside {} (separation sigma = {:.4f}); the goal cannot "
          "be reached without a collision",
          who, what, sigma));
    else if (sigma < clearance)
      warnings.push_back(fmt::format(
          "object.goal: at the goal {} is closer to {} than epsilons.clearance (sigma = {:.4f} < "
          "{}); the OCPs cannot reach the goal",
          who, what, sigma, clearance));
  };
  for (std::size_t j = 0; j < obstacles.size(); ++j)
    judge(ellipsoidSeparation<double>(ov, obstacles[j]), "the object",
          fmt::format("obstacles[{}]", j));
  std::vector<std::vector<WorldEllipsoid<double>>> vols(static_cast<std::size_t>(N));
  for (int i = 0; i < N; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    VecJ<double> qg;
    try {
      qg = goalConfiguration(sc.problem(), i);
    } catch (const std::exception& e) {
      warnings.push_back(
          fmt::format("object.goal: agents[{}]: no goal configuration ({}); its "
                      "volumes at the goal are not checked",
                      i, e.what()));
      continue;
    }
    RobotData d(team.robots[ui]);
    vols[ui] = volumesAt(team.robots[ui], d, qg);
    for (std::size_t j = 0; j < obstacles.size(); ++j) {
      double smin = std::numeric_limits<double>::infinity();
      for (const auto& v : vols[ui])
        smin = std::min(smin, ellipsoidSeparation<double>(v, obstacles[j]));
      judge(smin,
            fmt::format("agents[{}] ({}, goal q by inverse kinematics)", i, team.robots[ui].name),
            fmt::format("obstacles[{}]", j));
    }
  }
  for (int a = 0; a < N; ++a)
    for (int b = a + 1; b < N; ++b) {
      double smin = std::numeric_limits<double>::infinity();
      for (const auto& v : vols[static_cast<std::size_t>(a)])
        for (const auto& w : vols[static_cast<std::size_t>(b)])
          smin = std::min(smin, ellipsoidSeparation<double>(v, w));
      if (!(smin > 0.0))
        warnings.push_back(fmt::format(
            "object.goal: at the goal agents[{}] and agents[{}] overlap (separation sigma = "
            "{:.4f}, goal q by inverse kinematics)",
            a, b, smin));
    }
}

// the first lines: valid (and how many warnings), the warnings, the team and the object
void printScenarioSummary(const Scenario& sc, const std::string& path,
                          const std::vector<std::string>& warnings) {
  const TeamModel& team = sc.team();
  const ObjectModel& obj = team.object;
  const int N = team.agents();
  fmt::print("scenario '{}' ({}): valid{}\n", sc.name(), path,
             warnings.empty() ? std::string() : fmt::format(", {} warning(s)", warnings.size()));
  for (const std::string& w : warnings) fmt::print("  warning: {}\n", w);
  fmt::print(
      "  {} agents, task dim m = {}, h = {:g} s, N = {} stages (T_p = {:g} s), duration {:g} s, "
      "plant step {:g} s, {} obstacle(s)\n",
      N, team.m(), sc.dt(), sc.settingsOf(0).horizon, sc.settingsOf(0).horizon * sc.dt(),
      sc.duration(), sc.plant_dt(), sc.obstacles().size());
  fmt::print("  object '{}': mass {} kg, start x_O = {}, goal x_O = {}\n", obj.name, obj.mass,
             vec(sc.spec().object.start), vec(sc.x_des()));
}

// agent i at its start: type, start and goal q, grasp, the object pose its kinematics give,
// manipulability, separations to the obstacles and the other agents (vols: every agent's
// volumes at the start), and what its OCP holds
void printAgent(const Scenario& sc, int i,
                const std::vector<std::vector<WorldEllipsoid<double>>>& vols) {
  const ObjectModel& obj = sc.team().object;
  const int N = sc.team().agents();
  const auto ui = static_cast<std::size_t>(i);
  const CoupledAgentModel& a = sc.agents()[ui];
  const AgentSpec& as = sc.spec().agents[ui];
  const AgentOcpSettings& os = sc.settingsOf(i);
  fmt::print("agent {} '{}' ({}): {}, n = {}, c = {}, {} volumes\n", i + 1, a.robot.name,
             i == 0 ? "leader" : "follower", typeName(as.type), a.nq(), a.c, vols[ui].size());
  fmt::print("  start q ({}) = {}\n", as.q ? "given" : "inverse kinematics", vec(sc.q0()[ui]));
  fmt::print("  grasp ({}): p_EO = {}\n", as.grasp ? "given" : "derived from q", vec(a.grasp.p_EO));
  RobotData d(a.robot);
  forwardKinematics(a.robot, d, sc.q0()[ui]);
  computeJacobian(a.robot, d);
  GraspKinematicsTpl<double> gk;
  computeGraspKinematics(a.robot, obj, a.grasp, d, VecJ<double>::Zero(a.nq()), gk);
  const VecT<double> e = objectTaskError(obj.task, gk.x_O, sc.spec().object.start);
  fmt::print("  object pose from its kinematics x_O = {} (|x_O - start| = {:.2e})\n", vec(gk.x_O),
             e.norm());
  const double det = std::abs(manipulabilityDeterminant(d));
  fmt::print("  |det(J J^T)| = {:.4f}, margin {:.4f} over epsilons.det = {}\n", det,
             det - os.det_eps, os.det_eps);
  Eigen::Vector3d p_goal;
  Eigen::Matrix3d R_goal;
  poseFromObjectCoordinates(obj, sc.x_des(), Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(),
                            p_goal, R_goal);
  RobotData dg(a.robot);
  const IkResult ik = inverseKinematics(a.robot, obj, a.grasp, p_goal, R_goal, sc.q0()[ui], dg);
  forwardKinematics(a.robot, dg, ik.q);
  computeJacobian(a.robot, dg);
  fmt::print("  goal q (inverse kinematics) = {}, |det(J J^T)| there = {:.4f}\n", vec(ik.q),
             std::abs(manipulabilityDeterminant(dg)));
  for (std::size_t j = 0; j < sc.obstacles().size(); ++j) {
    double smin = std::numeric_limits<double>::infinity();
    const WorldEllipsoid<double> ow = toWorld<double>(sc.obstacles()[j]);
    for (const auto& v : vols[ui]) smin = std::min(smin, ellipsoidSeparation<double>(v, ow));
    fmt::print("  min separation sigma to obstacle {}: {:.4f}\n", j + 1, smin);
  }
  double sa = std::numeric_limits<double>::infinity();
  int closest = -1;
  for (int l = 0; l < N; ++l) {
    if (l == i) continue;
    for (const auto& v : vols[ui])
      for (const auto& w : vols[static_cast<std::size_t>(l)]) {
        const double s = ellipsoidSeparation<double>(v, w);
        if (s < sa) {
          sa = s;
          closest = l;
        }
      }
  }
  fmt::print("  min separation sigma to other agents: {:.4f} (agent {})\n", sa, closest + 1);
  fmt::print("  OCP: {} obstacle(s), {} other volumes{}\n", os.num_obstacles, os.num_other_volumes,
             i == 0 ? fmt::format(", {} attached follower volumes, {} follower arm-speed bounds",
                                  os.num_attached_volumes, os.follower_arm_speed_limits.size())
                    : std::string());
}

// the object's volume at the start against every obstacle, and the clearance the OCPs require
void printObjectSeparations(const Scenario& sc) {
  const ObjectModel& obj = sc.team().object;
  Eigen::Vector3d p_O;
  Eigen::Matrix3d R_O;
  poseFromObjectCoordinates(obj, sc.spec().object.start, Eigen::Vector3d::Zero(),
                            Eigen::Matrix3d::Identity(), p_O, R_O);
  const WorldEllipsoid<double> ov = objectVolume<double>(obj, p_O, R_O);
  for (std::size_t j = 0; j < sc.obstacles().size(); ++j)
    fmt::print("object: separation sigma to obstacle {}: {:.4f}\n", j + 1,
               ellipsoidSeparation<double>(ov, toWorld<double>(sc.obstacles()[j])));
  fmt::print("clearance required by the OCPs: sigma >= {}\n", sc.settingsOf(0).clearance);
}

}  // namespace

int runCheck(const std::string& path, const CheckOptions& options) {
  const Scenario sc = loadScenarioFile(path);
  const TeamModel& team = sc.team();
  const int N = team.agents();
  std::vector<std::string> warnings;
  buildRunnable(sc, path, warnings);
  checkGoal(sc, warnings);
  if (!options.write_scenario.empty()) {
    // the effective scenario of a valid file (its warnings do not stop it)
    const std::string yaml =
        scenarioToYaml(sc, YamlOptions{.expand_robots = options.expand_robots});
    if (options.write_scenario == "-") {
      fmt::print("{}", yaml);
      return 0;
    }
    writeFileAtomic(options.write_scenario, yaml);
  }
  printScenarioSummary(sc, path, warnings);

  std::vector<std::vector<WorldEllipsoid<double>>> vols;
  for (int i = 0; i < N; ++i)
    vols.push_back(
        volumesAt(team.robots[static_cast<std::size_t>(i)], sc.q0()[static_cast<std::size_t>(i)]));
  for (int i = 0; i < N; ++i) printAgent(sc, i, vols);
  printObjectSeparations(sc);
  if (!options.write_scenario.empty())
    fmt::print("wrote the effective scenario{} to {}\n",
               options.expand_robots ? " (robots as chains)" : "", options.write_scenario);
  return 0;
}

}  // namespace cotrans::app
