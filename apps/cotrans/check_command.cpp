#include "check_command.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <fmt/core.h>

#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/model/constraints.hpp"

namespace cotrans::app {

namespace {

std::string vec(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index k = 0; k < v.size(); ++k) s += fmt::format("{}{:.4f}", k ? ", " : "", v(k));
  return s + "]";
}

std::vector<WorldEllipsoid<double>> volumesAt(const RobotModel& r, const VecJ<double>& q) {
  RobotData d(r);
  forwardKinematics(r, d, q);
  std::array<WorldEllipsoid<double>, kMaxVolumes> v;
  const int n = agentVolumes(r, d, v);
  return {v.begin(), v.begin() + n};
}

const char* typeName(RobotType t) {
  return t == RobotType::kPlanarMobileManipulator ? "planar_mobile_manipulator"
                                                  : "floating_base_manipulator";
}

}  // namespace

int runCheck(const std::string& path) {
  const Scenario sc = loadScenarioFile(path);
  const TeamModel& team = sc.team;
  const ObjectModel& obj = team.object;
  const int N = team.agents();
  fmt::print("scenario '{}' ({}): valid\n", sc.name, path);
  fmt::print(
      "  {} agents, task dim m = {}, h = {:g} s, N = {} stages (T_p = {:g} s), duration {:g} s, "
      "plant step {:g} s, {} obstacle(s)\n",
      N, team.m(), sc.dt, sc.leader.horizon, sc.leader.horizon * sc.dt, sc.duration, sc.plant_dt,
      sc.obstacles.size());
  fmt::print("  object '{}': mass {} kg, start x_O = {}, goal x_O = {}\n", obj.name, obj.mass,
             vec(sc.spec.object.start), vec(sc.x_des));

  std::vector<std::vector<WorldEllipsoid<double>>> vols;
  for (int i = 0; i < N; ++i)
    vols.push_back(
        volumesAt(team.robots[static_cast<std::size_t>(i)], sc.q0[static_cast<std::size_t>(i)]));
  for (int i = 0; i < N; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const CoupledAgentModel& a = sc.agents[ui];
    const AgentSpec& as = sc.spec.agents[ui];
    const AgentOcpSettings& os = sc.settingsOf(i);
    fmt::print("agent {} '{}' ({}): {}, n = {}, c = {}, {} volumes\n", i + 1, a.robot.name,
               i == 0 ? "leader" : "follower", typeName(as.type), a.nq(), a.c, vols[ui].size());
    fmt::print("  start q ({}) = {}\n", as.q ? "given" : "inverse kinematics", vec(sc.q0[ui]));
    fmt::print("  grasp ({}): p_EO = {}\n", as.grasp ? "given" : "derived from q",
               vec(a.grasp.p_EO));
    RobotData d(a.robot);
    forwardKinematics(a.robot, d, sc.q0[ui]);
    computeJacobian(a.robot, d);
    GraspKinematicsTpl<double> gk;
    computeGraspKinematics(a.robot, obj, a.grasp, d, VecJ<double>::Zero(a.nq()), gk);
    VecT<double> e = gk.x_O - sc.spec.object.start;
    for (int r = 0; r < obj.m(); ++r)
      if (obj.taskRow(r) >= 3) e(r) = wrapAngle(e(r));
    fmt::print("  object pose from its kinematics x_O = {} (|x_O - start| = {:.2e})\n", vec(gk.x_O),
               e.norm());
    const double det = std::abs(manipulabilityDeterminant(d));
    fmt::print("  |det(J J^T)| = {:.4f}, margin {:.4f} over epsilons.det = {}\n", det,
               det - os.det_eps, os.det_eps);
    Eigen::Vector3d p_goal;
    Eigen::Matrix3d R_goal;
    poseFromObjectCoordinates(obj, sc.x_des, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(),
                              p_goal, R_goal);
    RobotData dg(a.robot);
    const IkResult ik = inverseKinematics(a.robot, obj, a.grasp, p_goal, R_goal, sc.q0[ui], dg);
    forwardKinematics(a.robot, dg, ik.q);
    computeJacobian(a.robot, dg);
    fmt::print("  goal q (inverse kinematics) = {}, |det(J J^T)| there = {:.4f}\n", vec(ik.q),
               std::abs(manipulabilityDeterminant(dg)));
    for (std::size_t j = 0; j < sc.obstacles.size(); ++j) {
      double smin = std::numeric_limits<double>::infinity();
      const WorldEllipsoid<double> ow = toWorld<double>(sc.obstacles[j]);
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
    fmt::print("  OCP: {} obstacle(s), {} other volumes{}\n", os.num_obstacles,
               os.num_other_volumes,
               i == 0 ? fmt::format(", {} attached follower volumes, {} follower arm-speed bounds",
                                    os.num_attached_volumes, os.follower_arm_speed_limits.size())
                      : std::string());
  }
  Eigen::Vector3d p_O;
  Eigen::Matrix3d R_O;
  poseFromObjectCoordinates(obj, sc.spec.object.start, Eigen::Vector3d::Zero(),
                            Eigen::Matrix3d::Identity(), p_O, R_O);
  const WorldEllipsoid<double> ov = objectVolume<double>(obj, p_O, R_O);
  for (std::size_t j = 0; j < sc.obstacles.size(); ++j)
    fmt::print("object: separation sigma to obstacle {}: {:.4f}\n", j + 1,
               ellipsoidSeparation<double>(ov, toWorld<double>(sc.obstacles[j])));
  fmt::print("clearance required by the OCPs: sigma >= {}\n", sc.leader.clearance);
  return 0;
}

}  // namespace cotrans::app
