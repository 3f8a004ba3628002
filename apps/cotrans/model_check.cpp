#include "model_check.hpp"

#include <algorithm>
#include <random>

#include <fmt/core.h>

#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/model/constraints.hpp"
#include "cotrans/model/mjcf.hpp"
#include "cotrans/sim/mujoco_model.hpp"

namespace cotrans::app {

namespace {

struct Tally {
  int failed = 0;
  void report(const std::string& what, double measured, double bound) {
    const bool ok = measured <= bound;
    if (!ok) ++failed;
    fmt::print("  [{}] {:<58} {:10.3e}  (bound {:.0e})\n", ok ? " ok " : "FAIL", what, measured,
               bound);
  }
};

// the paper's goal configurations: the bases moved by the object's translation along x
std::vector<VecJ<double>> paperGoalConfigurations(const Scenario& sc) {
  const std::vector<VecJ<double>>& q_start = sc.q0();
  const VecT<double> x_O_start = sc.spec().object.start;
  const VecT<double>& x_O_goal = sc.x_des();
  std::vector<VecJ<double>> q_goal = q_start;
  for (VecJ<double>& q : q_goal) q(0) += x_O_goal(0) - x_O_start(0);
  return q_goal;
}

// the object pose from each agent's coupled kinematics at the start and the goal, and inverse
// kinematics from those poses back to q_i
void checkCoupledKinematics(const Scenario& sc, const std::vector<VecJ<double>>& q_goal, Tally& t) {
  const TeamModel& team = sc.team();
  const std::vector<CoupledAgentModel>& agents = sc.agents();
  const std::vector<VecJ<double>>& q_start = sc.q0();
  const VecT<double> x_O_start = sc.spec().object.start;
  const VecT<double>& x_O_goal = sc.x_des();
  fmt::print("Coupled kinematics (eq. coupled kinematics): object pose from each agent\n");
  for (std::size_t i = 0; i < agents.size(); ++i) {
    CoupledAgentData d(agents[i]);
    const VecJ<double> zero = VecJ<double>::Zero(4);
    computeCoupledTerms(agents[i], d, q_start[i], zero);
    const VecT<double> xs = d.grasp.x_O;
    computeCoupledTerms(agents[i], d, q_goal[i], zero);
    const VecT<double> xg = d.grasp.x_O;
    fmt::print(
        "  agent {}: start x_O = [{:.4f} {:.4f} {:.4f} {:.4f}]  goal x_O = [{:.4f} {:.4f} "
        "{:.4f} {:.4f}]\n",
        i + 1, xs(0), xs(1), xs(2), xs(3), xg(0), xg(1), xg(2), xg(3));
    t.report(fmt::format("agent {} start/goal pose vs the paper's", i + 1),
             std::max((xs - x_O_start).norm(), (xg - x_O_goal).norm()), 1e-9);
    // inverse kinematics from the object pose recovers q_i
    RobotData rd(agents[i].robot);
    for (int which = 0; which < 2; ++which) {
      const VecT<double>& x = which == 0 ? x_O_start : x_O_goal;
      Eigen::Vector3d p;
      Eigen::Matrix3d R;
      poseFromObjectCoordinates(team.object, x, Eigen::Vector3d::Zero(),
                                Eigen::Matrix3d::Identity(), p, R);
      const IkResult ik = inverseKinematics(agents[i].robot, team.object, agents[i].grasp, p, R,
                                            jointRangeMidpoint(agents[i].robot), rd);
      const VecJ<double>& q_true = which == 0 ? q_start[i] : q_goal[i];
      t.report(fmt::format("agent {} IK of the {} pose recovers q_i", i + 1,
                           which == 0 ? "start" : "goal"),
               ik.converged && ik.within_limits ? (ik.q - q_true).norm() : 1.0, 1e-9);
    }
  }
}

// every robot's joint-space inertia and bias forces against MuJoCo's at random states
void checkDynamicsAgainstMujoco(const TeamModel& team, const ModelCheckOptions& options, Tally& t) {
  fmt::print("Joint-space dynamics against MuJoCo {} ({} random states per robot)\n",
             mujocoVersion(), options.mujoco_states);
  std::vector<RobotModel> robots = team.robots;
  robots.push_back(makeFloatingBaseManipulator("aerial", defaultAerialManipulatorParams()));
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (const RobotModel& r : robots) {
    MujocoModel mj(robotToMjcf(r));
    RobotData d(r);
    double worst = 0.0;
    for (int s = 0; s < options.mujoco_states; ++s) {
      VecJ<double> q(r.nq()), qd(r.nq());
      for (int k = 0; k < r.nq(); ++k) {
        const Joint& j = r.joints[static_cast<std::size_t>(k)];
        const double lo = std::isfinite(j.lower) ? j.lower : -2.0;
        const double hi = std::isfinite(j.upper) ? j.upper : 2.0;
        q(k) = 0.5 * (lo + hi) + 0.5 * (hi - lo) * uni(rng);
        qd(k) = uni(rng);
      }
      computeAgentTerms(r, d, q, qd);
      Eigen::MatrixXd M;
      Eigen::VectorXd bias;
      mj.jointSpaceTerms(q, qd, M, bias);
      worst = std::max(worst, (M - Eigen::MatrixXd(d.B)).cwiseAbs().maxCoeff() / (1.0 + M.norm()));
      worst = std::max(worst,
                       (bias - Eigen::VectorXd(d.h)).cwiseAbs().maxCoeff() / (1.0 + bias.norm()));
    }
    t.report(fmt::format("{} (n = {}): B vs mj_fullM, N qd + g vs qfrc_bias", r.name, r.nq()),
             worst, 1e-8);
  }
}

// the closed-chain plant without gravity and inputs: its energy and grasp consistency over time
void checkPlantEnergy(const Scenario& sc, const ModelCheckOptions& options, Tally& t) {
  fmt::print("Closed-chain plant: energy over {:.1f} s, gravity off, 1 ms RK4, no inputs\n",
             options.energy_seconds);
  const Scenario free_sc = sc.edited([](ScenarioSpec& s) { s.gravity.setZero(); });
  const TeamModel& free = free_sc.team();
  TeamData td(free);
  Eigen::VectorXd x = teamState(free, free_sc.q0());
  teamSetObjectVelocity(free, td, x, VecT<double>(Eigen::Vector4d(0.05, 0.05, -0.01, 0.03)));
  const double e0 = teamEnergy(free, td, x);
  const Eigen::VectorXd tau = Eigen::VectorXd::Zero(free.nu());
  const int steps = static_cast<int>(options.energy_seconds / 1e-3 + 0.5);
  double drift = 0.0, grasp = 0.0, min_det = 1e9;
  for (int s = 0; s < steps; ++s) {
    teamStepRK4(free, td, x, tau, 1e-3);
    drift = std::max(drift, std::abs(teamEnergy(free, td, x) - e0) / std::abs(e0));
    grasp = std::max(grasp, teamGraspViolation(free, td, x).pose);
    for (const RobotData& rd : td.robot) min_det = std::min(min_det, std::abs(rd.J.determinant()));
  }
  fmt::print("  initial energy {:.6f} J, smallest |det J_i| on the way {:.3f}\n", e0, min_det);
  t.report("relative energy drift", drift, 1e-6);
  t.report("grasp pose inconsistency", grasp, 1e-9);
}

}  // namespace

int runModelCheck(const ModelCheckOptions& options) {
  // the paper's example: the embedded scenarios/paper.yaml
  const Scenario sc = paperScenario();
  const TeamModel& team = sc.team();
  const std::vector<VecJ<double>> q_goal = paperGoalConfigurations(sc);
  Tally t;
  fmt::print("Paper example: {} agents, task space x y z phi, object {} kg\n", sc.agents().size(),
             team.object.mass);

  checkCoupledKinematics(sc, q_goal, t);
  checkDynamicsAgainstMujoco(team, options, t);
  checkPlantEnergy(sc, options, t);

  if (t.failed == 0) {
    fmt::print("\nAll model checks passed.\n");
    return 0;
  }
  fmt::print("\n{} model check(s) FAILED.\n", t.failed);
  return 1;
}

}  // namespace cotrans::app
