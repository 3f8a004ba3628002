#include "cotrans/model/team.hpp"

#include <gtest/gtest.h>

#include "../team_fixtures.hpp"
#include "../test_util.hpp"

namespace cotrans {
namespace {

struct EnergyRun {
  double drift = 0.0;       // max relative energy change
  double min_det = 1e9;     // smallest |det(J_i J_i^T)| on the way
  double grasp_pose = 0.0;  // largest grasp inconsistency
  double grasp_vel = 0.0;
};

EnergyRun runFree(const TeamModel& team, Eigen::VectorXd x, const VecT<double>& v_O, double T,
                  double dt) {
  TeamData d(team);
  teamSetObjectVelocity(team, d, x, v_O);
  const double e0 = teamEnergy(team, d, x);
  const Eigen::VectorXd tau = Eigen::VectorXd::Zero(team.nu());
  EnergyRun r;
  const int steps = static_cast<int>(T / dt + 0.5);
  for (int s = 0; s < steps; ++s) {
    teamStepRK4(team, d, x, tau, dt);
    r.drift = std::max(r.drift, std::abs(teamEnergy(team, d, x) - e0) / std::abs(e0));
    for (const RobotData& rd : d.robot)
      r.min_det = std::min(r.min_det, std::abs((rd.J * rd.J.transpose()).determinant()));
    const GraspViolation g = teamGraspViolation(team, d, x);
    r.grasp_pose = std::max(r.grasp_pose, g.pose);
    r.grasp_vel = std::max(r.grasp_vel, g.velocity);
  }
  return r;
}

TEST(Team, PaperTeamConservesEnergyWithoutGravityOverTenSeconds) {
  const test::PaperTeam ex = test::paperTeam(false);
  // this initial object velocity moves every arm (a1 and a2 of all agents) while staying clear of
  // the kinematic singularities sin(a_i1) = 0
  const EnergyRun r = runFree(ex.team, teamState(ex.team, ex.q_start),
                              VecT<double>(Eigen::Vector4d(0.05, 0.05, -0.01, 0.03)), 10.0, 1e-3);
  EXPECT_GT(r.min_det, 0.1);
  EXPECT_LT(r.drift, 1e-6);
  EXPECT_LT(r.grasp_pose, 1e-9);
  EXPECT_LT(r.grasp_vel, 1e-9);
}

TEST(Team, PaperTeamConservesEnergyWithGravity) {
  const test::PaperTeam ex = test::paperTeam(true);
  const EnergyRun r = runFree(ex.team, teamState(ex.team, ex.q_start),
                              VecT<double>(Eigen::Vector4d(0.05, 0.0, 0.3, 0.0)), 0.25, 1e-3);
  EXPECT_GT(r.min_det, 0.1);
  EXPECT_LT(r.drift, 1e-6);
}

TEST(Team, RedundantAerialTeamConservesEnergyIn6D) {
  const test::AerialTeam at = test::makeAerialTeam(false);
  VecT<double> v(6);
  v << 0.05, -0.03, 0.02, 0.05, -0.04, 0.06;
  const EnergyRun r = runFree(at.team, teamState(at.team, at.q), v, 3.0, 1e-3);
  EXPECT_GT(r.min_det, 1e-4);
  EXPECT_LT(r.drift, 1e-6);
  EXPECT_LT(r.grasp_pose, 1e-9);
}

// the accelerations of the plant satisfy the twice-differentiated grasp constraint of every agent
// and the object's Newton-Euler equation with the computed grasp wrenches
TEST(Team, ForwardDynamicsSatisfiesGraspAndObjectEquations) {
  const test::AerialTeam at = test::makeAerialTeam(true);
  std::mt19937 rng(11);
  TeamData d(at.team);
  Eigen::VectorXd x = teamState(at.team, at.q);
  VecT<double> v(6);
  v << 0.1, -0.2, 0.05, 0.3, -0.1, 0.2;
  teamSetObjectVelocity(at.team, d, x, v);
  Eigen::VectorXd tau(at.team.nu()), xdot;
  for (int k = 0; k < tau.size(); ++k) tau(k) = std::uniform_real_distribution<double>(-3, 3)(rng);
  teamForwardDynamics(at.team, d, x, tau, xdot);
  VecT<double> wrench = VecT<double>::Zero(6);
  for (int i = 0; i < at.team.agents(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const int n = at.team.robots[ui].nq();
    const int off = at.team.stateOffset(i);
    const RobotData& rd = d.robot[ui];
    const VecJ<double> qdd = xdot.segment(off + n, n);
    // joint-space dynamics with the grasp reaction
    EXPECT_TRUE(
        test::nearRelative(Eigen::VectorXd(rd.B * qdd + rd.h + rd.J.transpose() * d.lambda[ui]),
                           Eigen::VectorXd(tau.segment(at.team.inputOffset(i), n)), 1e-9));
    // end-effector acceleration equals the object's rigid-body acceleration at the grasp point
    const VecT<double> vdot_E = rd.J * qdd + rd.Jdot_qdot;
    const Vec6<double> vO = expandRows<double>(at.team.object.task, d.v_O);
    const Eigen::Vector3d w = vO.tail<3>();
    const Eigen::Vector3d r_OE = rd.p_E - d.p_O;
    VecT<double> expect(6);
    expect.head<3>() = d.vdot_O.head<3>() + d.vdot_O.tail<3>().cross(r_OE) + w.cross(w.cross(r_OE));
    expect.tail<3>() = d.vdot_O.tail<3>();
    EXPECT_TRUE(test::nearRelative(Eigen::VectorXd(vdot_E), Eigen::VectorXd(expect), 1e-9));
    wrench += d.J_Oi[ui].transpose() * d.lambda[ui];
  }
  const VecT<double> lhs = objectInertia<double>(at.team.object, d.R_O) * d.vdot_O +
                           objectBias<double>(at.team.object, d.R_O, d.v_O) +
                           objectGravity<double>(at.team.object);
  EXPECT_TRUE(test::nearRelative(Eigen::VectorXd(lhs), Eigen::VectorXd(wrench), 1e-9));
}

TEST(Team, ProjectionRemovesGraspDriftAndKeepsAgentOne) {
  const test::PaperTeam ex = test::paperTeam();
  TeamData d(ex.team);
  Eigen::VectorXd x = teamState(ex.team, ex.q_start);
  teamSetObjectVelocity(ex.team, d, x, VecT<double>(Eigen::Vector4d(0.1, 0.0, 0.05, 0.1)));
  const Eigen::VectorXd x1 = x.segment(0, 8);
  x(9) += 1e-4;   // agent 2 y_B
  x(10) -= 1e-4;  // agent 2 a1
  x(13) += 1e-3;  // agent 2 a1 rate
  EXPECT_GT(teamGraspViolation(ex.team, d, x).pose, 1e-5);
  teamProject(ex.team, d, x);
  const GraspViolation g = teamGraspViolation(ex.team, d, x);
  EXPECT_LT(g.pose, 1e-12);
  EXPECT_LT(g.velocity, 1e-12);
  EXPECT_EQ((x.segment(0, 8) - x1).norm(), 0.0);
}

TEST(Team, ValidateRejectsMismatchedTaskSpaces) {
  test::PaperTeam ex = test::paperTeam();
  ex.team.robots[1] = makeFloatingBaseManipulator("aerial", defaultAerialManipulatorParams());
  EXPECT_THROW(ex.team.validate(), std::invalid_argument);
  ex = test::paperTeam();
  ex.team.grasps.pop_back();
  EXPECT_THROW(ex.team.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace cotrans

namespace cotrans {
namespace {

TEST(Team, SingularConfigurationIsReportedNotIntegratedAsNaN) {
  const test::PaperTeam ex = test::paperTeam(false);
  TeamData d(ex.team);
  std::vector<VecJ<double>> q = ex.q_start;
  // agent 1 with a straight arm (a1 = 0): J_1 loses rank
  q[0](2) = 0.0;
  q[0](3) = 0.0;
  const Eigen::VectorXd x = teamState(ex.team, q);
  Eigen::VectorXd xdot;
  try {
    teamForwardDynamics(ex.team, d, x, Eigen::VectorXd::Zero(ex.team.nu()), xdot);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("agent 1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cotrans
