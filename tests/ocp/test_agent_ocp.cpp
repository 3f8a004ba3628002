#include "cotrans/ocp/agent_ocp.hpp"

#include <cstdlib>

#include <gtest/gtest.h>

#include "../test_util.hpp"
#include "cotrans/io/scenario.hpp"
#include "cotrans/model/paper_example.hpp"
#include "cotrans/solver/ipopt_solver.hpp"

namespace cotrans {
namespace {

// fills an OCP's input from the paper scenario's start: other agents at their start volumes
void fillInput(const Scenario& sc, AgentOcp& ocp, int agent) {
  AgentOcpInput& in = ocp.input();
  const int n = sc.agents[static_cast<std::size_t>(agent)].nq();
  in.x0 = VecX<double>::Zero(2 * n);
  in.x0.head(n) = sc.q0[static_cast<std::size_t>(agent)];
  in.u_prev = VecT<double>::Zero(sc.team.m());
  in.x_des = sc.x_des;
  in.obstacles = sc.obstacles;
  in.others.assign(static_cast<std::size_t>(ocp.settings().horizon + 1), {});
  for (int l = 0; l < sc.team.agents(); ++l) {
    if (l == agent) continue;
    RobotData d(sc.team.robots[static_cast<std::size_t>(l)]);
    forwardKinematics(sc.team.robots[static_cast<std::size_t>(l)], d,
                      sc.q0[static_cast<std::size_t>(l)]);
    std::array<WorldEllipsoid<double>, kMaxVolumes> v;
    const int nv = agentVolumes(sc.team.robots[static_cast<std::size_t>(l)], d, v);
    for (auto& k : in.others) k.insert(k.end(), v.begin(), v.begin() + nv);
  }
  in.attached.clear();
  if (ocp.settings().role == AgentRole::kLeader) {
    // the other agents' start volumes relative to the object's start pose (R_O = R_x(pi/2))
    const Eigen::Vector3d p_O(0.0, sc.x_des(1), sc.x_des(2));
    const Eigen::Matrix3d R_O = axisAngle<double>(Eigen::Vector3d::UnitX(), sc.x_des(3));
    for (const auto& v : in.others[0]) {
      WorldEllipsoid<double> a;
      a.c = R_O.transpose() * (v.c - p_O);
      a.Sigma = R_O.transpose() * v.Sigma * R_O;
      in.attached.push_back(a);
    }
  }
  in.follower_rate_maps.clear();
  if (ocp.settings().role == AgentRole::kLeader)
    for (std::size_t f = 0; f < ocp.settings().follower_arm_speed_limits.size(); ++f)
      in.follower_rate_maps.push_back(
          Eigen::MatrixXd::Constant(2, 4, 0.3 + 0.1 * static_cast<double>(f)));
  in.follower_q.clear();
  in.follower_pose_maps.clear();
  if (ocp.settings().role == AgentRole::kLeader)
    for (std::size_t f = 0; f < ocp.settings().follower_q_lower.size(); ++f) {
      in.follower_q.push_back(sc.q0[f + 1]);
      in.follower_pose_maps.push_back(
          Eigen::MatrixXd::Constant(4, 4, 0.2 - 0.1 * static_cast<double>(f)));
    }
  CoupledAgentData cd(sc.agents[0]);
  computeCoupledTerms(sc.agents[0], cd, sc.q0[0], VecJ<double>::Zero(4));
  in.x_O0 = cd.grasp.x_O;
  in.x_O0(0) -= 0.1;
  in.ref_x_O.assign(static_cast<std::size_t>(ocp.settings().horizon + 1), cd.grasp.x_O);
  in.ref_v_O.assign(static_cast<std::size_t>(ocp.settings().horizon + 1), VecT<double>::Zero(4));
  ocp.updateInputReference();
}

Eigen::VectorXd perturbedGuess(AgentOcp& ocp, std::mt19937& rng) {
  Eigen::VectorXd w = ocp.initialGuess();
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (Eigen::Index i = 0; i < w.size(); ++i) w(i) += u(rng);
  for (int k = 0; k < ocp.settings().horizon; ++k)
    for (int c = 0; c < ocp.model().m(); ++c) w(ocp.inputIndex(k) + c) += 20 * u(rng);
  if (ocp.numVariables() > ocp.stateIndex(ocp.settings().horizon) + ocp.model().nx())
    w(ocp.slackIndex()) = 0.3;
  return w;
}

TEST(AgentOcp, ObjectiveGradientAndConstraintJacobianMatchFiniteDifferences) {
  const Scenario sc = paperScenario();
  std::mt19937 rng(71);
  for (int agent : {0, 1}) {
    AgentOcp ocp(sc.agents[static_cast<std::size_t>(agent)], agent == 0 ? sc.leader : sc.follower);
    fillInput(sc, ocp, agent);
    for (int point = 0; point < 2; ++point) {
      // at rest (the initial guess) and at a perturbed point
      const Eigen::VectorXd w = point == 0 ? ocp.initialGuess() : perturbedGuess(ocp, rng);
      Eigen::VectorXd grad;
      ocp.objectiveGradient(w, grad);
      const Eigen::MatrixXd fd_grad = test::finiteDifference<Eigen::VectorXd>(
          [&](const Eigen::VectorXd& y) { return Eigen::VectorXd::Constant(1, ocp.objective(y)); },
          w);
      EXPECT_TRUE(test::nearRelative(Eigen::MatrixXd(grad.transpose()), fd_grad, 1e-6));
      std::vector<int> rows, cols;
      ocp.jacobianStructure(rows, cols);
      Eigen::VectorXd vals;
      ocp.jacobianValues(w, vals);
      ASSERT_EQ(static_cast<std::size_t>(vals.size()), rows.size());
      Eigen::MatrixXd J = Eigen::MatrixXd::Zero(ocp.numConstraints(), ocp.numVariables());
      for (std::size_t k = 0; k < rows.size(); ++k)
        J(rows[k], cols[k]) += vals(static_cast<Eigen::Index>(k));
      const Eigen::MatrixXd fd = test::finiteDifference<Eigen::VectorXd>(
          [&](const Eigen::VectorXd& y) {
            Eigen::VectorXd g;
            ocp.constraints(y, g);
            return g;
          },
          w);
      EXPECT_TRUE(test::nearRelative(J, fd, 1e-6)) << "agent " << agent << " point " << point;
    }
  }
}

TEST(AgentOcp, LeaderSolvesFromThePaperStart) {
  const Scenario sc = paperScenario();
  AgentOcp ocp(sc.agents[0], sc.leader);
  fillInput(sc, ocp, 0);
  NlpSolverSettings s = sc.solver;
  s.print_level = std::getenv("COTRANS_IPOPT_PRINT") ? 5 : 0;
  IpoptSolver solver(s);
  NlpPoint start;
  start.w = ocp.initialGuess();
  const NlpSolveResult r = solver.solve(ocp, start);
  EXPECT_TRUE(r.ok()) << toString(r.status) << " after " << r.iterations << " iterations";
  EXPECT_LT(r.constraint_violation, 1e-6);
  std::printf("leader solve: %s, %d iterations, %.1f ms\n", toString(r.status), r.iterations,
              1e3 * r.solve_time_s);
}

}  // namespace
}  // namespace cotrans

namespace cotrans {
namespace {

// the quasi-infinite-horizon terminal weight solves the discrete Riccati equation of the
// linearized leader at its goal equilibrium
TEST(AgentOcp, LqrTerminalWeightSolvesTheRiccatiEquation) {
  const Scenario sc = paperScenario();
  AgentOcp ocp(sc.agents[0], sc.leader);
  VecX<double> xg = VecX<double>::Zero(8);
  xg.head(4) = makePaperExample().q_goal[0];
  ocp.input().x0 = xg;
  ocp.input().x_des = sc.x_des;
  ocp.updateInputReference();
  const VecT<double> ug = ocp.input().u_ref;
  // the goal is an equilibrium of the leader's own model under u_g
  EXPECT_LT((ocp.integrate(xg, ug) - xg).norm(), 1e-10);
  const Eigen::MatrixXd P = lqrTerminalWeight(ocp, xg, ug);
  EXPECT_LT((P - P.transpose()).norm(), 1e-12);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P).eigenvalues().minCoeff(), 0.0);
  // residual of the Riccati equation in error coordinates, recomputed here
  Eigen::MatrixXd A, B;
  ocp.stageJacobians(xg, ug, A, B);
  auto ad = std::make_unique<CoupledAgentDataTpl<AD>>(sc.agents[0]);
  VecT<double> xo, vo;
  MatD dx, dv;
  objectStateDerivatives(sc.agents[0], *ad, xg, xo, vo, dx, dv);
  Eigen::MatrixXd T(8, 8);
  T.topRows(4) = dx;
  T.bottomRows(4) = dv;
  const Eigen::MatrixXd Ae = T * A * T.inverse(), Be = T * B;
  const Eigen::MatrixXd Qd = 0.1 * Eigen::MatrixXd(sc.leader.Q.asDiagonal());
  const Eigen::MatrixXd Rd = 0.1 * Eigen::MatrixXd(sc.leader.R.asDiagonal());
  const Eigen::MatrixXd res =
      Qd + Ae.transpose() * P * Ae -
      Ae.transpose() * P * Be * (Rd + Be.transpose() * P * Be).inverse() * Be.transpose() * P * Ae -
      P;
  EXPECT_LT(res.norm(), 1e-8 * P.norm());
  // the closed loop of the linearization is stable
  const Eigen::MatrixXd K = (Rd + Be.transpose() * P * Be).inverse() * Be.transpose() * P * Ae;
  const Eigen::VectorXcd ev = (Ae - Be * K).eigenvalues();
  EXPECT_LT(ev.cwiseAbs().maxCoeff(), 1.0);
}

}  // namespace
}  // namespace cotrans
