#include "cotrans/model/coupled.hpp"

#include <memory>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "../team_fixtures.hpp"
#include "../test_util.hpp"

namespace cotrans {
namespace {

std::vector<CoupledAgentModel> allAgents() {
  std::vector<CoupledAgentModel> agents = test::paperTeam().agents;
  const test::AerialTeam at = test::makeAerialTeam();
  agents.insert(agents.end(), at.agents.begin(), at.agents.end());
  return agents;
}

VecX<double> randomState(const CoupledAgentModel& a, std::mt19937& rng) {
  VecX<double> x(a.nx());
  x.head(a.nq()) = test::randomConfiguration(a.robot, rng, 2.0, 0.1);
  x.tail(a.nq()) = test::randomVector(a.nq(), rng);
  return x;
}

// eq. (main_system): f~_i solves the agent's coupled equation M~ qdd + C~ qd + g~ = J_Oi^T u
TEST(Coupled, AgentModelSatisfiesItsCoupledEquation) {
  std::mt19937 rng(31);
  for (const CoupledAgentModel& a : allAgents()) {
    CoupledAgentData d(a);
    for (int t = 0; t < 20; ++t) {
      const VecX<double> x = randomState(a, rng);
      const VecT<double> u = test::randomVector(a.m(), rng, 5.0).head(a.m());
      coupledDynamics(a, d, x, u);
      const VecJ<double> qdd = d.xdot.tail(a.nq());
      EXPECT_TRUE(test::nearRelative(Eigen::VectorXd(d.Mt * qdd + d.Ctqd + d.gt),
                                     Eigen::VectorXd(d.grasp.J_Oi.transpose() * u), 1e-9));
      EXPECT_LT((d.Mt * d.Mhat - MatTT<double>::Identity(a.m(), a.m())).norm(), 1e-9);
      EXPECT_TRUE(test::nearRelative(Eigen::VectorXd(d.xdot.head(a.nq())),
                                     Eigen::VectorXd(x.tail(a.nq())), 0.0));
    }
  }
}

TEST(Coupled, DynamicsDerivativesMatchFiniteDifferences) {
  // central differences: error O(h^2) + O(1e-16 |intermediate| / h); the aerial agents' null-
  // space controller goes through M_i = (J B^-1 J^T)^-1, and h = 1e-5 is where the two meet
  // (errors 1e-8 to 3e-7 against the AD derivatives; 2e-6 at h = 1e-6, 1e-5 at h = 1e-7)
  constexpr double kStep = 1e-5;
  std::mt19937 rng(32);
  for (const CoupledAgentModel& a : allAgents()) {
    auto ad = std::make_unique<CoupledAgentDataTpl<AD>>(a);
    CoupledAgentData d(a);
    for (int t = 0; t < 10; ++t) {
      const VecX<double> x = randomState(a, rng);
      const VecT<double> u = test::randomVector(a.m(), rng, 5.0).head(a.m());
      VecX<double> f;
      MatD A, Bu;
      coupledDynamicsDerivatives(a, *ad, x, u, f, A, Bu);
      coupledDynamics(a, d, x, u);
      EXPECT_TRUE(test::nearRelative(Eigen::VectorXd(f), Eigen::VectorXd(d.xdot), 1e-12));
      const Eigen::MatrixXd fdA = test::finiteDifference<VecX<double>>(
          [&](const VecX<double>& y) {
            coupledDynamics(a, d, y, u);
            return Eigen::VectorXd(d.xdot);
          },
          x, kStep);
      const Eigen::MatrixXd fdB = test::finiteDifference<VecT<double>>(
          [&](const VecT<double>& v) {
            coupledDynamics(a, d, x, v);
            return Eigen::VectorXd(d.xdot);
          },
          u, kStep);
      EXPECT_TRUE(test::nearRelative(Eigen::MatrixXd(A), fdA, 1e-6)) << a.robot.name;
      EXPECT_TRUE(test::nearRelative(Eigen::MatrixXd(Bu), fdB, 1e-6)) << a.robot.name;
    }
  }
}

// The paper's claim (Section 4): if every agent satisfies its own f~_i with one common object
// motion, the sum of the agents' equations is the coupled model, so the true closed-chain plant
// produces that motion. Instantaneous check at random consistent states.
TEST(Coupled, AgentsOwnModelsWithOneObjectMotionAreTheClosedChainDynamics) {
  std::mt19937 rng(33);
  struct Case {
    TeamModel team;
    std::vector<CoupledAgentModel> agents;
    std::vector<VecJ<double>> q;
  };
  std::vector<Case> cases;
  {
    const test::PaperTeam ex = test::paperTeam();
    cases.push_back({ex.team, ex.agents, ex.q_start});
    const test::AerialTeam at = test::makeAerialTeam();
    cases.push_back({at.team, at.agents, at.q});
  }
  for (const Case& c : cases) {
    TeamData td(c.team);
    const int m = c.team.m();
    for (int t = 0; t < 10; ++t) {
      Eigen::VectorXd x = teamState(c.team, c.q);
      teamSetObjectVelocity(c.team, td, x, test::randomVector(m, rng, 0.3).head(m));
      const VecT<double> vdot_des = test::randomVector(m, rng, 1.0).head(m);
      Eigen::VectorXd tau(c.team.nu());
      for (int i = 0; i < c.team.agents(); ++i) {
        const auto ui = static_cast<std::size_t>(i);
        const CoupledAgentModel& a = c.agents[ui];
        const int n = a.nq();
        const int off = c.team.stateOffset(i);
        CoupledAgentData d(a);
        computeCoupledTerms(a, d, x.segment(off, n), x.segment(off + n, n));
        // a joint acceleration giving the common object acceleration: J_iO (J qdd + Jdot qd)
        // + Jdot_iO v_i = vdot_des (minimum norm for redundant agents)
        const MatTJ<double> Jt = d.grasp.J_iO * d.robot.J;
        const VecT<double> rhs = vdot_des - d.grasp.J_iO * d.robot.Jdot_qdot - d.grasp.Jdot_iO_v;
        const VecJ<double> qdd = Jt.transpose() * (Jt * Jt.transpose()).ldlt().solve(rhs);
        // the input that makes the agent's own model M~ qdd + C~ qd + g~ = J_Oi^T u hold
        const VecT<double> u =
            d.grasp.J_Oi.transpose().lu().solve(VecT<double>(d.Mt * qdd + d.Ctqd + d.gt));
        tau.segment(c.team.inputOffset(i), n) = jointTorque(d.robot, u);  // eq. (tau and u)
      }
      Eigen::VectorXd xdot;
      teamForwardDynamics(c.team, td, x, tau, xdot);
      EXPECT_TRUE(test::nearRelative(Eigen::VectorXd(td.vdot_O), Eigen::VectorXd(vdot_des), 1e-8))
          << td.vdot_O.transpose() << " vs " << vdot_des.transpose();
    }
  }
}

// Leader failover (docs/controllers.md): a dead agent's robot is passive (its drives compensate
// its own gravity, passiveTorque) and the live agents carry it, each its renormalized share of
// the object plus the passive load M_L, b_L (PassiveLoad) evaluated at the state. At that state
// the live agents' own models with one common object motion give the plant's closed-chain object
// acceleration, the passive robot included; without the load they do not.
TEST(Coupled, LiveAgentsModelsWithThePassiveLoadAreTheClosedChainDynamics) {
  std::mt19937 rng(35);
  struct Case {
    TeamModel team;
    std::vector<CoupledAgentModel> agents;
    std::vector<VecJ<double>> q;
  };
  std::vector<Case> cases;
  {
    const test::PaperTeam ex = test::paperTeam();
    cases.push_back({ex.team, ex.agents, ex.q_start});
    const test::AerialTeam at = test::makeAerialTeam();
    cases.push_back({at.team, at.agents, at.q});
  }
  for (const Case& c : cases) {
    TeamData td(c.team);
    const int m = c.team.m();
    const int N = c.team.agents();
    for (int dead = 0; dead < N; ++dead)
      for (int t = 0; t < 5; ++t) {
        Eigen::VectorXd x = teamState(c.team, c.q);
        for (int i = 0; i < N; ++i) {  // a random configuration near the start, re-grasped
          const int off = c.team.stateOffset(i);
          const int n = c.team.robots[static_cast<std::size_t>(i)].nq();
          if (i == 0) x.segment(off, n) += 0.05 * test::randomVector(n, rng);
        }
        for (int it = 0; it < 5; ++it) teamProject(c.team, td, x);  // grasps consistent to 1e-13
        teamSetObjectVelocity(c.team, td, x, test::randomVector(m, rng, 0.3).head(m));
        const VecT<double> vdot_des = test::randomVector(m, rng, 1.0).head(m);
        const PassiveLoad load = passiveLoad(c.team, td, x, {dead});
        ASSERT_FALSE(load.empty());
        double live_sum = 0.0;
        for (int i = 0; i < N; ++i)
          if (i != dead) live_sum += c.agents[static_cast<std::size_t>(i)].c;
        for (const bool with_load : {true, false}) {
          Eigen::VectorXd u(N * m);
          u.setZero();
          for (int i = 0; i < N; ++i) {
            if (i == dead) continue;
            const auto ui = static_cast<std::size_t>(i);
            CoupledAgentModel a = c.agents[ui];
            a.c /= live_sum;  // renormalized over the live agents
            if (with_load) a.load = load;
            const int n = a.nq();
            const int off = c.team.stateOffset(i);
            CoupledAgentData d(a);
            computeCoupledTerms(a, d, x.segment(off, n), x.segment(off + n, n));
            const MatTJ<double> Jt = d.grasp.J_iO * d.robot.J;
            const VecT<double> rhs =
                vdot_des - d.grasp.J_iO * d.robot.Jdot_qdot - d.grasp.Jdot_iO_v;
            const VecJ<double> qdd = Jt.transpose() * (Jt * Jt.transpose()).ldlt().solve(rhs);
            u.segment(i * m, m) =
                d.grasp.J_Oi.transpose().lu().solve(VecT<double>(d.Mt * qdd + d.Ctqd + d.gt));
          }
          std::vector<char> passive(static_cast<std::size_t>(N), 0);
          passive[static_cast<std::size_t>(dead)] = 1;
          Eigen::VectorXd xdot;
          teamForwardDynamics(c.team, td, x, u, TeamInput::kTaskWrenches, 0.0, xdot, &passive);
          const double err = (td.vdot_O - vdot_des).norm();
          if (with_load)
            EXPECT_LT(err, 1e-8 * std::max(1.0, vdot_des.norm()))
                << "dead " << dead << ": " << td.vdot_O.transpose() << " vs "
                << vdot_des.transpose();
          else
            EXPECT_GT(err, 1e-4) << "dead " << dead << ": the load must matter";
        }
      }
  }
}

// Over-actuated agents (n_i > m): the robot's null-space controller tau_bar_i (RobotModel::
// nullspace_damping) sets the joint accelerations the task leaves open. The agent's model
// (nullSpaceControlled) and the plant (teamAccelerations with task wrenches, tau = J^T u +
// tau_bar) must give the same qdd_i for every agent, null space included, when the agents'
// inputs produce one common object motion; and the model's null-space part is the damping
// -(I - Jbar J) K_N qd.
TEST(Coupled, NullSpaceControllerOfTheModelIsThePlants) {
  std::mt19937 rng(34);
  test::AerialTeam at = test::makeAerialTeam();
  // a posture away from the configuration, so that the stiffness term acts too
  for (std::size_t i = 0; i < at.agents.size(); ++i) {
    Eigen::VectorXd posture = at.q[i];
    for (int k : at.agents[i].robot.arm_joints) posture(k) += 0.2;
    at.agents[i].robot.nullspace_posture = posture;
    at.team.robots[i].nullspace_posture = posture;
  }
  TeamData td(at.team);
  const int m = at.team.m();
  for (int t = 0; t < 10; ++t) {
    Eigen::VectorXd x = teamState(at.team, at.q);
    teamSetObjectVelocity(at.team, td, x, test::randomVector(m, rng, 0.3).head(m));
    // a null-space velocity too: qd_i + (I - J^+ J) z
    for (int i = 0; i < at.team.agents(); ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const int n = at.agents[ui].nq();
      const int off = at.team.stateOffset(i);
      RobotData rd(at.agents[ui].robot);
      forwardKinematics(at.agents[ui].robot, rd, VecJ<double>(x.segment(off, n)));
      computeJacobian(at.agents[ui].robot, rd);
      const Eigen::MatrixXd J = rd.J;
      const Eigen::MatrixXd P =
          Eigen::MatrixXd::Identity(n, n) - J.completeOrthogonalDecomposition().pseudoInverse() * J;
      x.segment(off + n, n) += P * test::randomVector(n, rng, 0.3).head(n);
    }
    const VecT<double> vdot_des = test::randomVector(m, rng, 1.0).head(m);
    Eigen::VectorXd U(at.team.agents() * m);
    std::vector<VecJ<double>> qdd_model;
    for (int i = 0; i < at.team.agents(); ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const CoupledAgentModel& a = at.agents[ui];
      const int n = a.nq();
      ASSERT_GT(n, m);
      const int off = at.team.stateOffset(i);
      CoupledAgentData d(a);
      computeCoupledTerms(a, d, x.segment(off, n), x.segment(off + n, n));
      const MatTJ<double> Jt = d.grasp.J_iO * d.robot.J;
      const VecT<double> rhs = vdot_des - d.grasp.J_iO * d.robot.Jdot_qdot - d.grasp.Jdot_iO_v;
      const VecJ<double> qdd = Jt.transpose() * (Jt * Jt.transpose()).ldlt().solve(rhs);
      const VecT<double> u =
          d.grasp.J_Oi.transpose().lu().solve(VecT<double>(d.Mt * qdd + d.Ctqd + d.gt));
      U.segment(i * m, m) = u;
      const VecX<double> xi = x.segment(off, 2 * n);
      coupledDynamics(a, d, xi, u);
      qdd_model.push_back(d.xdot.tail(n));
      // the null-space part is the controller's: (I - Jbar J) qdd = -(I - Jbar J) a_N,
      // a_N = K_N qd + K_P P_J e, e = q - q_ref on the arm joints, P_J = I - J^T (J J^T)^-1 J
      const Eigen::MatrixXd Jbar = d.robot.Binv_JT * d.robot.M;
      const Eigen::MatrixXd Ndc = Eigen::MatrixXd::Identity(n, n) - Jbar * d.robot.J;
      const Eigen::MatrixXd Jr = d.robot.J;
      const Eigen::MatrixXd PJ =
          Eigen::MatrixXd::Identity(n, n) - Jr.transpose() * (Jr * Jr.transpose()).inverse() * Jr;
      Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
      for (int k : a.robot.arm_joints)
        e(k) = a.robot.nullspace_stiffness * (xi(k) - a.robot.nullspace_posture(k));
      const Eigen::VectorXd aN = a.robot.nullspace_damping * xi.tail(n) + PJ * e;
      EXPECT_GT((Ndc * aN).norm(), 1e-3);
      EXPECT_TRUE(test::nearRelative(Eigen::VectorXd(Ndc * qdd_model.back()),
                                     Eigen::VectorXd(-Ndc * aN), 1e-9));
    }
    Eigen::VectorXd xdot;
    teamForwardDynamics(at.team, td, x, U, TeamInput::kTaskWrenches, 0.0, xdot);
    EXPECT_TRUE(test::nearRelative(Eigen::VectorXd(td.vdot_O), Eigen::VectorXd(vdot_des), 1e-8));
    for (int i = 0; i < at.team.agents(); ++i) {
      const int n = at.agents[static_cast<std::size_t>(i)].nq();
      const int off = at.team.stateOffset(i);
      EXPECT_TRUE(test::nearRelative(Eigen::VectorXd(xdot.segment(off + n, n)),
                                     Eigen::VectorXd(qdd_model[static_cast<std::size_t>(i)]), 1e-8))
          << "agent " << i << ": plant " << xdot.segment(off + n, n).transpose() << " model "
          << qdd_model[static_cast<std::size_t>(i)].transpose();
    }
  }
}

// With the end effector held (J qdd = 0) and at rest, the null-space controller's posture term
// is a restoring stiffness: the linearized self-motion z'' = -K z (z: coordinates on a basis Z of
// the null space of J, in B's metric) has K symmetric positive semi-definite, K_P Z^T S^T S Z,
// positive definite for the aerial preset (its 3 arm joints span its 3-D self-motion). The
// unprojected posture term a_N = K_P e gave K = (Z^T B Z)^-1 Z^T B S^T S Z, with an eigenvalue of
// -0.084 K_P at aerial_team.yaml's start: the arm drifted into a joint limit after the goal.
TEST(Coupled, NullSpacePostureStiffnessRestoresThePostureWithTheEndEffectorHeld) {
  const test::AerialTeam at = test::makeAerialTeam();
  for (std::size_t i = 0; i < at.agents.size(); ++i) {
    SCOPED_TRACE(i);
    RobotModel robot = at.agents[i].robot;
    const int n = robot.nq();
    robot.nullspace_posture = at.q[i];
    const VecJ<double> qd = VecJ<double>::Zero(n);
    RobotData rd(robot);
    // qdd with the end effector held: B qdd = tau_bar - h + J^T lambda, J qdd = 0
    const auto heldQdd = [&](const VecJ<double>& q) {
      computeAgentTerms(robot, rd, q, qd);
      const Eigen::MatrixXd B = rd.B, J = rd.J;
      const Eigen::VectorXd a =
          B.llt().solve(Eigen::VectorXd(nullSpaceTorque(robot, rd, q, qd) - rd.h));
      const Eigen::MatrixXd BiJt = B.llt().solve(J.transpose());
      const Eigen::VectorXd lambda = -(J * BiJt).ldlt().solve(J * a);
      return Eigen::VectorXd(a + BiJt * lambda);
    };
    const VecJ<double> q0 = at.q[i];
    computeAgentTerms(robot, rd, q0, qd);
    const Eigen::MatrixXd B = rd.B, J = rd.J;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
    const Eigen::MatrixXd Z = svd.matrixV().rightCols(n - robot.m());
    const Eigen::MatrixXd A = Z.transpose() * B * Z;
    const Eigen::VectorXd zdd0 = A.llt().solve(Z.transpose() * B * heldQdd(q0));
    EXPECT_LT(zdd0.norm(), 1e-9);  // the posture is an equilibrium
    const double eps = 1e-6;
    Eigen::MatrixXd K(n - robot.m(), n - robot.m());
    for (int k = 0; k < K.cols(); ++k) {
      const VecJ<double> q = q0 + eps * Z.col(k);
      K.col(k) = -(A.llt().solve(Z.transpose() * B * heldQdd(q)) - zdd0) / eps;
    }
    EXPECT_LT((K - K.transpose()).norm(), 1e-4 * K.norm());
    const Eigen::VectorXd lambda =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (K + K.transpose())).eigenvalues();
    EXPECT_GT(lambda.minCoeff(), 1e-3) << lambda.transpose();
  }
}

// The null-space torque produces no end-effector acceleration: J B^-1 tau_bar = 0; and it is 0
// for a robot with n_i = m (the paper's).
TEST(Coupled, NullSpaceTorqueMovesNoEndEffector) {
  std::mt19937 rng(35);
  for (const CoupledAgentModel& a : allAgents()) {
    RobotData rd(a.robot);
    for (int t = 0; t < 5; ++t) {
      const VecX<double> x = randomState(a, rng);
      const VecJ<double> q = x.head(a.nq()), qd = x.tail(a.nq());
      computeAgentTerms(a.robot, rd, q, qd);
      const VecJ<double> tb = nullSpaceTorque(a.robot, rd, q, qd);
      if (a.nq() == a.m()) {
        EXPECT_EQ(tb.norm(), 0.0);
        continue;
      }
      EXPECT_GT(tb.norm(), 1e-3);
      EXPECT_LT((rd.Binv_JT.transpose() * tb).norm(), 1e-9 * (1 + tb.norm()));
    }
  }
}

// The same claim along a trajectory: agents evaluate their own models at the plant's state (at
// every Runge-Kutta stage) for a prescribed object acceleration; the plant's object follows the
// prescribed motion to integration accuracy.
TEST(Coupled, ClosedChainPlantFollowsTheMotionTheAgentsModelsPrescribe) {
  const test::PaperTeam ex = test::paperTeam();
  const TeamModel& team = ex.team;
  TeamData td(team);
  std::vector<std::unique_ptr<CoupledAgentData>> ds;
  for (const CoupledAgentModel& a : ex.agents) ds.push_back(std::make_unique<CoupledAgentData>(a));
  const Eigen::Vector4d A(0.3, -0.2, 0.05, 0.1);
  const double w = 2.0;
  auto vdot_des = [&](double t) { return VecT<double>(A * std::sin(w * t)); };
  auto tauOf = [&](double t, const Eigen::VectorXd& x) {
    Eigen::VectorXd tau(team.nu());
    for (int i = 0; i < 3; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      CoupledAgentData& d = *ds[ui];
      const int off = team.stateOffset(i);
      computeCoupledTerms(ex.agents[ui], d, x.segment(off, 4), x.segment(off + 4, 4));
      const MatTJ<double> Jt = d.grasp.J_iO * d.robot.J;
      const VecT<double> rhs = vdot_des(t) - d.grasp.J_iO * d.robot.Jdot_qdot - d.grasp.Jdot_iO_v;
      const VecJ<double> qdd = Jt.lu().solve(rhs);
      const VecT<double> u =
          d.grasp.J_Oi.transpose().lu().solve(VecT<double>(d.Mt * qdd + d.Ctqd + d.gt));
      tau.segment(team.inputOffset(i), 4) = jointTorque(d.robot, u);
    }
    return tau;
  };
  Eigen::VectorXd x = teamState(team, ex.q_start);
  Eigen::VectorXd k1, k2, k3, k4;
  const double dt = 1e-3;
  const int steps = 2000;
  for (int s = 0; s < steps; ++s) {
    const double t = s * dt;
    teamForwardDynamics(team, td, x, tauOf(t, x), k1);
    const Eigen::VectorXd x2 = x + 0.5 * dt * k1;
    teamForwardDynamics(team, td, x2, tauOf(t + 0.5 * dt, x2), k2);
    const Eigen::VectorXd x3 = x + 0.5 * dt * k2;
    teamForwardDynamics(team, td, x3, tauOf(t + 0.5 * dt, x3), k3);
    const Eigen::VectorXd x4 = x + dt * k3;
    teamForwardDynamics(team, td, x4, tauOf(t + dt, x4), k4);
    x += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    teamProject(team, td, x);
    ASSERT_TRUE(x.allFinite()) << "step " << s;
  }
  const double T = steps * dt;
  // x_O(T) = x_O(0) + A (T - sin(wT)/w) / w   (theta = psi = 0, so J_Or = I)
  const VecT<double> expect = ex.x_O_start + VecT<double>(A * (T - std::sin(w * T) / w) / w);
  teamGraspViolation(team, td, x);  // evaluates the object through agent 1
  const VecT<double> got = objectCoordinates<double>(team.object, td.p_O, td.R_O);
  EXPECT_LT((got - expect).norm(), 1e-9) << got.transpose() << " vs " << expect.transpose();
}

TEST(Coupled, LoadSharesMustBePositiveAndSumToOne) {
  std::vector<CoupledAgentModel> agents = test::paperTeam().agents;
  EXPECT_NO_THROW(validateLoadShares(agents));
  agents[0].c = 0.4;  // sum 1.1
  EXPECT_THROW(validateLoadShares(agents), std::invalid_argument);
  agents[0].c = -0.1;
  agents[1].c = 0.9;
  EXPECT_THROW(validateLoadShares(agents), std::invalid_argument);
}

}  // namespace
}  // namespace cotrans
