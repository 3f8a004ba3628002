// The centralized baseline's OCP: exact derivatives, its model against the plant, a solve.
#include "cotrans/ocp/centralized_ocp.hpp"

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "../team_fixtures.hpp"
#include "../test_util.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/solver/ipopt_solver.hpp"
#include "stage_transition_check.hpp"

namespace cotrans {
namespace {

std::unique_ptr<CentralizedOcp> makeOcpPtr(const Scenario& sc) {
  auto p = std::make_unique<CentralizedOcp>(sc.team(), sc.agents(), sc.settingsOf(0));
  CentralizedOcp& ocp = *p;
  ocp.input().X0 = teamState(sc.team(), sc.q0());
  ocp.input().U_prev = Eigen::VectorXd::Zero(ocp.nU());
  ocp.input().x_des = sc.x_des();
  ocp.input().obstacles = sc.obstacles();
  ocp.updateInputReference();
  return p;
}

Eigen::MatrixXd denseJacobian(CentralizedOcp& ocp, const Eigen::VectorXd& w) {
  std::vector<int> rows, cols;
  ocp.jacobianStructure(rows, cols);
  Eigen::VectorXd vals;
  ocp.jacobianValues(w, vals);
  EXPECT_EQ(static_cast<std::size_t>(vals.size()), rows.size());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(ocp.numConstraints(), ocp.numVariables());
  for (std::size_t k = 0; k < rows.size(); ++k)
    J(rows[k], cols[k]) += vals(static_cast<Eigen::Index>(k));
  return J;
}

TEST(CentralizedOcp, ObjectiveGradientAndConstraintJacobianMatchFiniteDifferences) {
  // with Problem 1's joint input bounds on every joint of every agent: their rows in x_i,k,
  // u_i,k and u_i,k-1
  const Scenario sc = paperScenario().edited([](ScenarioSpec& e) {
    e.horizon = 2;  // keeps the dense finite differences quick
    for (AgentSpec& a : e.agents) {
      a.tau_max = Eigen::VectorXd::Constant(1, 8.0);
      a.dtau_max = Eigen::VectorXd::Constant(1, 40.0);
    }
  });
  const auto owner = makeOcpPtr(sc);
  CentralizedOcp& ocp = *owner;
  // 3 agents, 2 stages, 4 joints each, 3 rows per joint
  EXPECT_EQ(ocp.numConstraints() - makeOcpPtr(paperScenario().edited([](ScenarioSpec& e) {
                                     e.horizon = 2;
                                   }))->numConstraints(),
            3 * 2 * 4 * 3);
  ocp.input().U_prev.setConstant(1.5);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(-0.05, 0.05);
  // at rest (the initial guess: constants and seeded values mix in the AD terms, which once
  // exposed a wrong derivative of Eigen's LLT on AutoDiff) and at a perturbed point
  for (int point = 0; point < 2; ++point) {
    Eigen::VectorXd w = ocp.initialGuess();
    if (point == 1) {
      for (Eigen::Index i = 0; i < w.size(); ++i) w(i) += uni(rng);
      for (int k = 0; k < 2; ++k)
        for (int c = 0; c < ocp.nU(); ++c) w(ocp.inputIndex(k) + c) += 20 * uni(rng);
    }
    Eigen::VectorXd grad;
    ocp.objectiveGradient(w, grad);
    const Eigen::MatrixXd fd_grad = test::finiteDifference<Eigen::VectorXd>(
        [&](const Eigen::VectorXd& y) { return Eigen::VectorXd::Constant(1, ocp.objective(y)); },
        w);
    EXPECT_TRUE(test::nearRelative(Eigen::MatrixXd(grad.transpose()), fd_grad, 1e-6)) << point;
    const Eigen::MatrixXd J = denseJacobian(ocp, w);
    const Eigen::MatrixXd fd = test::finiteDifference<Eigen::VectorXd>(
        [&](const Eigen::VectorXd& y) {
          Eigen::VectorXd g;
          ocp.constraints(y, g);
          return g;
        },
        w);
    EXPECT_TRUE(test::nearRelative(J, fd, 1e-6)) << point;
  }
  // the chunked AD (36 directions in chunks of at most 30) is exercised
  EXPECT_GT(ocp.nX() + ocp.nU(), kMaxDer);
}

// One stage of the OCP's model (RK4, h = 0.1) against the plant (RK4 at 1 ms with projection
// and tau = J^T u recomputed every step): the same closed-chain dynamics.
// Nlp::stageTransition (the SQP's rollout) is the map the dynamics rows compare X_{k+1} with.
TEST(CentralizedOcp, StageTransitionIsTheMapOfTheDynamicsRows) {
  const Scenario sc = paperScenario().edited([](ScenarioSpec& e) { e.horizon = 3; });
  const auto owner = makeOcpPtr(sc);
  CentralizedOcp& ocp = *owner;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-0.05, 0.05);
  Eigen::VectorXd w = ocp.initialGuess();
  for (Eigen::Index i = 0; i < w.size(); ++i) w(i) += uni(rng);
  test::expectStageTransitionIsTheDynamicsRowsMap(ocp, w, "centralized");
}

TEST(CentralizedOcp, StageModelAgreesWithThePlant) {
  const Scenario sc = paperScenario();
  const auto owner = makeOcpPtr(sc);
  CentralizedOcp& ocp = *owner;
  Eigen::VectorXd U = ocp.input().U_ref;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> uni(-2.0, 2.0);
  for (Eigen::Index i = 0; i < U.size(); ++i) U(i) += uni(rng);
  auto plant = [&](double dt) {
    Eigen::VectorXd X = ocp.input().X0;
    TeamData td(sc.team());
    Eigen::VectorXd tau(sc.team().nu());
    const int steps = static_cast<int>(std::lround(sc.dt() / dt));
    for (int s = 0; s < steps; ++s) {
      for (int i = 0; i < sc.team().agents(); ++i) {
        RobotData& rd = td.robot[static_cast<std::size_t>(i)];
        forwardKinematics(sc.team().robots[static_cast<std::size_t>(i)], rd,
                          X.segment(sc.team().stateOffset(i), 4));
        computeJacobian(sc.team().robots[static_cast<std::size_t>(i)], rd);
        tau.segment(sc.team().inputOffset(i), 4) =
            jointTorque(rd, VecT<double>(U.segment(4 * i, 4)));
      }
      teamStepRK4(sc.team(), td, X, tau, dt);
    }
    return X;
  };
  const Scenario sc4 = sc.edited([](ScenarioSpec& e) { e.controller.substeps = 4; });
  const auto owner4 = makeOcpPtr(sc4);
  const Eigen::VectorXd X0 = ocp.input().X0;
  const Eigen::VectorXd Xm1 = ocp.integrate(X0, U), Xm4 = owner4->integrate(X0, U);
  const Eigen::VectorXd Xp = plant(1e-3), Xp_fine = plant(1e-4);
  EXPECT_GT((Xp - X0).norm(), 1e-3);  // it moved
  const double err1 = (Xm1 - Xp).cwiseAbs().maxCoeff();
  const double err4 = (Xm4 - Xp_fine).cwiseAbs().maxCoeff();
  const double err_fine = (Xm4 - Xp).cwiseAbs().maxCoeff();
  std::printf(
      "stage model vs plant: %.2e (RK4 h, plant 1 ms), %.2e (RK4 h/4, plant 1 ms), "
      "%.2e (RK4 h/4, plant 0.1 ms)\n",
      err1, err_fine, err4);
  EXPECT_LT(err1, 1e-4);
  // the difference is the plant's zero-order hold of tau over its step: it vanishes with it
  EXPECT_LT(err4, err_fine / 5.0);
  EXPECT_LT(err4, 1e-5);
}

TEST(CentralizedOcp, LqrTerminalWeightIsACostToGoOfTheTeam) {
  const Scenario sc = paperScenario();
  const auto owner = makeOcpPtr(sc);
  CentralizedOcp& ocp = *owner;
  const test::PaperTeam ex = test::paperTeam();
  const Eigen::VectorXd Xg = teamState(sc.team(), ex.q_goal);
  ocp.input().X0 = Xg;
  ocp.updateInputReference();
  const Eigen::VectorXd Ug = ocp.input().U_ref;
  // the goal is an equilibrium of the team under the gravity-compensating inputs
  EXPECT_LT((ocp.integrate(Xg, Ug) - Xg).norm(), 1e-9);
  const Eigen::MatrixXd P = centralizedLqrTerminalWeight(ocp, Xg, Ug);
  EXPECT_LT((P - P.transpose()).norm(), 1e-10 * P.norm());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P).eigenvalues().minCoeff(), 0.0);
  // P >= h Q (the first stage cost)
  const Eigen::MatrixXd diff = P - 0.1 * Eigen::MatrixXd(sc.settingsOf(0).Q.asDiagonal());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(diff).eigenvalues().minCoeff(), -1e-9);
  // Independent check on the x direction, which decouples in the paper's example (every agent
  // translates its base along x): the team is a double integrator of effective mass m_x,
  // measured here from the response to a force, driven by three inputs. Its scalar discrete
  // Riccati equation, iterated here, must give the x block of P.
  Eigen::VectorXd dU = Eigen::VectorXd::Zero(12);
  dU(0) = 1.0;
  const double acc = 2.0 * ocp.errorOf(ocp.integrate(Xg, Ug + dU))(0) / (0.1 * 0.1);
  const double mx = 1.0 / acc;
  EXPECT_GT(mx, 5.0);  // agents and object together
  const double h = 0.1;
  Eigen::Matrix2d A2;
  A2 << 1, h, 0, 1;
  Eigen::MatrixXd B2(2, 3);
  for (int c = 0; c < 3; ++c) B2.col(c) << 0.5 * h * h / mx, h / mx;
  const Eigen::Matrix2d Q2 = h * 0.5 * Eigen::Matrix2d::Identity();
  const Eigen::Matrix3d R2 = h * 0.5 * Eigen::Matrix3d::Identity();
  Eigen::Matrix2d P2 = Q2;
  for (int it = 0; it < 100000; ++it) {
    const Eigen::MatrixXd K =
        (R2 + B2.transpose() * P2 * B2).ldlt().solve(B2.transpose() * P2 * A2);
    P2 = Q2 + A2.transpose() * P2 * A2 - A2.transpose() * P2 * B2 * K;
  }
  EXPECT_NEAR(P(0, 0), P2(0, 0), 2e-3 * P2(0, 0));
  EXPECT_NEAR(P(0, 4), P2(0, 1), 2e-3 * P2(0, 1));
  EXPECT_NEAR(P(4, 4), P2(1, 1), 2e-3 * P2(1, 1));
}

TEST(CentralizedOcp, SolvesFromThePaperStart) {
  const Scenario sc = paperScenario();
  const auto owner = makeOcpPtr(sc);
  CentralizedOcp& ocp = *owner;
  NlpSolverSettings s = sc.solver();
  s.print_level = std::getenv("COTRANS_IPOPT_PRINT") ? 5 : 0;
  s.max_cpu_time_s = 20.0;
  IpoptSolver solver(s);
  NlpPoint start;
  start.w = ocp.initialGuess();
  const NlpSolveResult r = solver.solve(ocp, start);
  EXPECT_TRUE(r.ok()) << toString(r.status) << " after " << r.iterations << " iterations";
  EXPECT_LT(r.constraint_violation, 1e-6);
  // the plan moves the object towards the goal
  const VecE<double> e0 = ocp.errorOf(ocp.input().X0);
  const VecE<double> eN =
      ocp.errorOf(r.point.w.segment(ocp.stateIndex(sc.settingsOf(0).horizon), ocp.nX()));
  EXPECT_LT(eN.head(4).norm(), e0.head(4).norm());
  std::printf("centralized solve: %s, %d iterations, %.1f ms\n", toString(r.status), r.iterations,
              1e3 * r.solve_time_s);
}

}  // namespace
}  // namespace cotrans
