#include "cotrans/ocp/agent_ocp.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../team_fixtures.hpp"
#include "../test_util.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/sim/scenario.hpp"
#include "cotrans/solver/ipopt_solver.hpp"
#include "cotrans/solver/sqp_solver.hpp"
#include "stage_transition_check.hpp"

namespace cotrans {
namespace {

// fills an OCP's input from the paper scenario's start: other agents at their start volumes,
// those of lower priority (l > agent) carried with the object (AgentOcpInput::carried_others)
void fillInput(const Scenario& sc, AgentOcp& ocp, int agent) {
  AgentOcpInput& in = ocp.input();
  // the object's start pose (R_O = R_x(phi))
  const Eigen::Vector3d p_O(0.0, sc.x_des()(1), sc.x_des()(2));
  const Eigen::Matrix3d R_O = axisAngle<double>(Eigen::Vector3d::UnitX(), sc.x_des()(3));
  auto inObjectFrame = [&](const WorldEllipsoid<double>& v) {
    WorldEllipsoid<double> a;
    a.c = R_O.transpose() * (v.c - p_O);
    a.Sigma = R_O.transpose() * v.Sigma * R_O;
    return a;
  };
  const int n = sc.agents()[static_cast<std::size_t>(agent)].nq();
  in.x0 = VecX<double>::Zero(2 * n);
  in.x0.head(n) = sc.q0()[static_cast<std::size_t>(agent)];
  in.u_prev = VecT<double>::Zero(sc.team().m());
  in.x_des = sc.x_des();
  in.obstacles = sc.obstacles();
  in.others.assign(static_cast<std::size_t>(ocp.settings().horizon + 1), {});
  in.carried_others.clear();
  in.attached.clear();
  for (int l = 0; l < sc.team().agents(); ++l) {
    if (l == agent) continue;
    RobotData d(sc.team().robots[static_cast<std::size_t>(l)]);
    forwardKinematics(sc.team().robots[static_cast<std::size_t>(l)], d,
                      sc.q0()[static_cast<std::size_t>(l)]);
    std::array<WorldEllipsoid<double>, kMaxVolumes> v;
    const int nv = agentVolumes(sc.team().robots[static_cast<std::size_t>(l)], d, v);
    for (int j = 0; j < nv; ++j) {
      const WorldEllipsoid<double>& vj = v[static_cast<std::size_t>(j)];
      if (l > agent)
        in.carried_others.push_back(inObjectFrame(vj));
      else
        for (auto& k : in.others) k.push_back(vj);
      // the leader's followers, relative to the object's start pose
      if (ocp.settings().role == AgentRole::kLeader) in.attached.push_back(inObjectFrame(vj));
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
      in.follower_q.push_back(sc.q0()[f + 1]);
      in.follower_pose_maps.push_back(
          Eigen::MatrixXd::Constant(4, 4, 0.2 - 0.1 * static_cast<double>(f)));
    }
  CoupledAgentData cd(sc.agents()[0]);
  computeCoupledTerms(sc.agents()[0], cd, sc.q0()[0], VecJ<double>::Zero(4));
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

// The leader with the exact follower rows (AgentOcpSettings::follower_models): the followers'
// configurations by inverse kinematics at each node, their singularity rows and the input rows
// of the wrenches they need along the plan and of their change over each stage.
AgentOcpSettings exactFollowerLeader(const Scenario& sc) {
  AgentOcpSettings st = sc.settingsOf(0);
  st.follower_models.assign(sc.agents().begin() + 1, sc.agents().end());
  st.bound_follower_singularity = true;
  st.follower_u_max.clear();
  st.follower_du_max.clear();
  for (int l = 1; l < sc.team().agents(); ++l) {
    st.follower_u_max.push_back(sc.settingsOf(l).u_max);
    st.follower_du_max.push_back(sc.settingsOf(l).du_max);
  }
  st.follower_input_margin = 0.05;
  return st;
}

// variant 0: the leader, 1: a follower, 2: the leader with the exact follower rows
int agentOf(int variant) {
  return variant == 1 ? 1 : 0;
}
AgentOcpSettings settingsOf(const Scenario& sc, int variant) {
  return variant == 2   ? exactFollowerLeader(sc)
         : variant == 1 ? sc.settingsOf(1)
                        : sc.settingsOf(0);
}

// the paper's team with Problem 1's joint input bounds on every joint (tight enough to matter)
Scenario torqueScenario() {
  return paperScenario().edited([](ScenarioSpec& s) {
    for (AgentSpec& a : s.agents) {
      a.tau_max = Eigen::VectorXd::Constant(1, 8.0);
      a.dtau_max = Eigen::VectorXd::Constant(1, 40.0);
    }
  });
}

// variants 3, 4: the leader and a follower of torqueScenario() (the joint input rows of every
// stage in x_k, u_k and u_{k-1})
TEST(AgentOcp, ObjectiveGradientAndConstraintJacobianMatchFiniteDifferences) {
  const Scenario paper = paperScenario();
  const Scenario torque = torqueScenario();
  std::mt19937 rng(71);
  for (int variant : {0, 1, 2, 3, 4}) {
    const Scenario& sc = variant >= 3 ? torque : paper;
    const int agent = agentOf(variant == 4 ? 1 : variant % 3);
    AgentOcp ocp(sc.agents()[static_cast<std::size_t>(agent)],
                 settingsOf(sc, variant == 4 ? 1 : variant % 3));
    if (variant >= 3) {
      EXPECT_GT(ocp.numConstraints(), AgentOcp(paper.agents()[static_cast<std::size_t>(agent)],
                                               settingsOf(paper, variant == 4 ? 1 : 0))
                                          .numConstraints());
    }
    fillInput(sc, ocp, agent);
    for (int point = 0; point < 2; ++point) {
      // at rest (the initial guess) and at a perturbed point
      Eigen::VectorXd w = point == 0 ? ocp.initialGuess() : perturbedGuess(ocp, rng);
      if (variant == 2)  // object poses the followers reach: the nodes' positions unperturbed
        for (int k = 0; k <= ocp.settings().horizon; ++k)
          w.segment(ocp.stateIndex(k), ocp.model().nq()) = ocp.input().x0.head(ocp.model().nq());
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
      EXPECT_TRUE(test::nearRelative(J, fd, 1e-6))
          << "variant " << variant << " point " << point << " (path rows from " << ocp.pathRow(1)
          << ", " << ocp.pathConstraintsPerNode() << " per node; " << ocp.numConstraints()
          << " rows)";
    }
  }
}

// AgentOcpInput::carried_others ride with the planned object pose: when a node's configuration
// translates the agent and its object together, its separation from a carried volume stays the
// same, while that from a volume fixed in the world (a higher-priority agent's prediction)
// changes.
TEST(AgentOcp, CarriedVolumesOfLowerPriorityAgentsMoveWithThePlannedObject) {
  const Scenario sc = paperScenario();
  AgentOcp ocp(sc.agents()[1], sc.settingsOf(1));  // follower 2: agent 1 fixed, agent 3 carried
  fillInput(sc, ocp, 1);
  const int nvol = countVolumes(sc.team().robots[1]);
  const int n_obs = static_cast<int>(sc.obstacles().size());
  const int n_fixed = static_cast<int>(ocp.input().others[1].size());
  const int n_carried = static_cast<int>(ocp.input().carried_others.size());
  ASSERT_GT(n_fixed, 0);
  ASSERT_GT(n_carried, 0);
  const int fixed0 = ocp.pathRow(1) + nvol * n_obs;
  const int carried0 = fixed0 + nvol * n_fixed;
  Eigen::VectorXd w = ocp.initialGuess(), g0, g1;
  ocp.constraints(w, g0);
  w(ocp.stateIndex(1)) += 0.3;  // node 1: the base 0.3 m along x, the arm as it is
  ocp.constraints(w, g1);
  for (int r = carried0; r < carried0 + nvol * n_carried; ++r) EXPECT_NEAR(g1(r), g0(r), 1e-9);
  double moved = 0.0;
  for (int r = fixed0; r < carried0; ++r) moved = std::max(moved, std::abs(g1(r) - g0(r)));
  EXPECT_GT(moved, 1e-3);
  // a count other than num_other_volumes is refused
  ocp.input().carried_others.clear();
  for (auto& k : ocp.input().others) k.clear();
  EXPECT_THROW(ocp.constraints(w, g1), std::invalid_argument);  // the count is checked
}

// The joint input rows are Problem 1's tau and tau_dot (jointInputs) at each stage, and the
// bounds their tightened limits: at stage 0 tau(x_0, u_prev) is left unbounded (measured).
TEST(AgentOcp, JointInputRowsAreTheTorquesOfEachStage) {
  const Scenario sc = torqueScenario();
  const CoupledAgentModel& model = sc.agents()[0];
  AgentOcpSettings st = sc.settingsOf(0);
  AgentOcp ocp(model, st);
  fillInput(sc, ocp, 0);
  std::mt19937 rng(3);
  ocp.input().u_prev = test::randomVector(4, rng, 3.0);
  const Eigen::VectorXd w = perturbedGuess(ocp, rng);
  Eigen::VectorXd g, wl, wh, gl, gh;
  ocp.constraints(w, g);
  ocp.bounds(wl, wh, gl, gh);
  const int n = model.nq(), N = st.horizon;
  const int rows = 3 * n;  // tau, tau at the previous input, tau_dot of every joint
  const int first = ocp.numConstraints() - N * rows;
  RobotData d(model.robot);
  for (int k = 0; k < N; ++k) {
    const VecX<double> x = w.segment(ocp.stateIndex(k), 2 * n);
    const VecT<double> u = w.segment(ocp.inputIndex(k), 4);
    const VecT<double> up =
        k == 0 ? ocp.input().u_prev : VecT<double>(w.segment(ocp.inputIndex(k - 1), 4));
    forwardKinematics(model.robot, d, x.head(n));
    computeJacobian(model.robot, d);
    const Eigen::VectorXd tau = d.J.transpose() * u, tau_end = d.J.transpose() * up;
    for (int j = 0; j < n; ++j) {
      const int r = first + k * rows;
      EXPECT_NEAR(g(r + j), tau(j), 1e-12);
      EXPECT_NEAR(g(r + n + j), tau_end(j), 1e-12);
      EXPECT_DOUBLE_EQ(gh(r + j), 0.95 * 8.0);
      EXPECT_DOUBLE_EQ(gl(r + j), -0.95 * 8.0);
      EXPECT_EQ(std::isinf(gh(r + n + j)), k == 0);
      EXPECT_DOUBLE_EQ(gh(r + 2 * n + j), 0.95 * 40.0);
    }
  }
}

// The SQP's one-pass linearization (values out of the chunked AD passes) against the separate
// evaluations the line search and Ipopt use.
TEST(AgentOcp, LinearizationEqualsTheSeparateEvaluations) {
  const Scenario sc = paperScenario();
  std::mt19937 rng(5);
  for (int variant : {0, 1, 2}) {
    const int agent = agentOf(variant);
    AgentOcp ocp(sc.agents()[static_cast<std::size_t>(agent)], settingsOf(sc, variant));
    fillInput(sc, ocp, agent);
    const Eigen::VectorXd w = perturbedGuess(ocp, rng);
    const Eigen::VectorXd lam = Eigen::VectorXd::Zero(ocp.numConstraints());
    double f = 0.0;
    Eigen::VectorXd grad, g, jac, hess;
    ocp.linearization(w, 0.7, lam, f, grad, g, jac, hess);
    Eigen::VectorXd grad2, g2, jac2, hess2;
    const double f2 = ocp.objective(w);
    ocp.objectiveGradient(w, grad2);
    ocp.constraints(w, g2);
    ocp.jacobianValues(w, jac2);
    ocp.hessianValues(w, 0.7, lam, hess2);
    EXPECT_NEAR(f, f2, 1e-12 * (1.0 + std::abs(f2))) << "agent " << agent;
    ASSERT_EQ(g.size(), g2.size());
    ASSERT_EQ(jac.size(), jac2.size());
    ASSERT_EQ(hess.size(), hess2.size());
    EXPECT_LT((grad - grad2).cwiseAbs().maxCoeff(), 1e-10 * (1.0 + grad2.cwiseAbs().maxCoeff()));
    EXPECT_LT((g - g2).cwiseAbs().maxCoeff(), 1e-11 * (1.0 + g2.cwiseAbs().maxCoeff()))
        << "agent " << agent;
    EXPECT_EQ((jac - jac2).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_LT((hess - hess2).cwiseAbs().maxCoeff(), 1e-10 * (1.0 + hess2.cwiseAbs().maxCoeff()));
  }
}

// Nlp::stageTransition (the SQP's rollout) is the map the dynamics rows compare x_{k+1} with:
// Phi_k = g_dyn,k + x_{k+1}, for every stage of the leader's and a follower's problem.
TEST(AgentOcp, StageTransitionIsTheMapOfTheDynamicsRows) {
  const Scenario sc = paperScenario();
  std::mt19937 rng(11);
  for (int agent : {0, 1}) {
    AgentOcp ocp(sc.agents()[static_cast<std::size_t>(agent)],
                 agent == 0 ? sc.settingsOf(0) : sc.settingsOf(1));
    fillInput(sc, ocp, agent);
    test::expectStageTransitionIsTheDynamicsRowsMap(ocp, perturbedGuess(ocp, rng),
                                                    "agent " + std::to_string(agent));
  }
}

// a's and b's linearizations at w are the same, bit for bit
void expectSameLinearization(AgentOcp& a, AgentOcp& b, const Eigen::VectorXd& w) {
  const Eigen::VectorXd lam = Eigen::VectorXd::Zero(a.numConstraints());
  double fa = 0.0, fb = 0.0;
  Eigen::VectorXd ga, gb, ca, cb, ja, jb, ha, hb;
  a.linearization(w, 1.0, lam, fa, ga, ca, ja, ha);
  b.linearization(w, 1.0, lam, fb, gb, cb, jb, hb);
  EXPECT_EQ(fa, fb);
  EXPECT_EQ(ga, gb);
  EXPECT_EQ(ca, cb);
  EXPECT_EQ(ja, jb);
  EXPECT_EQ(ha, hb);
}

// The linearization's stages and nodes run as tasks on the worker pool: one thread and all of
// them give the same numbers, bit for bit.
TEST(AgentOcp, LinearizationDoesNotDependOnTheThreadCount) {
  const Scenario sc = paperScenario();
  std::mt19937 rng(6);
  for (int variant : {0, 1, 2}) {
    const int agent = agentOf(variant);
    AgentOcpSettings s1 = settingsOf(sc, variant);
    AgentOcpSettings s2 = s1;
    s1.threads = 1;
    s2.threads = 0;
    AgentOcp a(sc.agents()[static_cast<std::size_t>(agent)], s1);
    AgentOcp b(sc.agents()[static_cast<std::size_t>(agent)], s2);
    fillInput(sc, a, agent);
    fillInput(sc, b, agent);
    for (int rep = 0; rep < 3; ++rep) {
      const Eigen::VectorXd w = perturbedGuess(a, rng);
      expectSameLinearization(a, b, w);
      Eigen::VectorXd ca, cb;
      a.constraints(w, ca);
      b.constraints(w, cb);
      EXPECT_EQ(ca, cb);
      // the one-pass evaluation gives the separate calls' values, bit for bit
      double fe = 0.0;
      Eigen::VectorXd ge;
      b.evaluate(w, fe, ge);
      EXPECT_EQ(fe, a.objective(w));
      EXPECT_EQ(ge, ca);
    }
  }
}

// The prefetched stage sensitivities change nothing: a linearization at the prefetched point
// equals one without prefetch bit for bit, taking stages first..N-1 from the prefetch; a stage
// whose (x_k, u_k) differs from the prefetched one in one bit is computed again.
TEST(AgentOcp, PrefetchedStagesGiveTheSameLinearizationBitForBit) {
  const Scenario sc = paperScenario();
  std::mt19937 rng(8);
  for (int agent : {0, 1}) {
    const AgentOcpSettings& st = agent == 0 ? sc.settingsOf(0) : sc.settingsOf(1);
    const int N = st.horizon;
    AgentOcp a(sc.agents()[static_cast<std::size_t>(agent)], st);
    AgentOcp b(sc.agents()[static_cast<std::size_t>(agent)], st);
    fillInput(sc, a, agent);
    fillInput(sc, b, agent);
    auto expectSame = [&](const Eigen::VectorXd& w) { expectSameLinearization(a, b, w); };
    EXPECT_EQ(a.prefetchSeconds(), 0.0);
    for (int first : {0, 1, N - 1}) {
      const Eigen::VectorXd w = perturbedGuess(a, rng);
      a.prefetchDynamics(w, first);
      expectSame(w);
      EXPECT_EQ(a.takePrefetchHits(), N - first) << "first " << first;
      EXPECT_EQ(b.takePrefetchHits(), 0);
      EXPECT_GT(a.prefetchSeconds(), 0.0);
      // evaluating again at the same point uses the same prefetch
      expectSame(w);
      EXPECT_EQ(a.takePrefetchHits(), N - first);
    }
    // one bit of one input of stage 2 changed: that stage is computed, the others prefetched
    Eigen::VectorXd w = perturbedGuess(a, rng);
    a.prefetchDynamics(w, 1);
    w(a.inputIndex(2)) = std::nextafter(w(a.inputIndex(2)), 1e9);
    expectSame(w);
    EXPECT_EQ(a.takePrefetchHits(), N - 2);
    // a prefetch the OCP is destroyed with is waited for
    a.prefetchDynamics(w, 0);
  }
  EXPECT_THROW(
      {
        AgentOcp c(sc.agents()[0], sc.settingsOf(0));
        c.prefetchDynamics(Eigen::VectorXd::Zero(3));
      },
      std::invalid_argument);
}

// f~'s Jacobian from the chunked AD passes and the closed-form d f~/du against one dynamic-size
// AD pass over all 2n + m directions, on the paper agent (n = 4) and the aerial manipulator
// (n = 9: a chunk straddles q and qd).
TEST(AgentOcp, ChunkedDynamicsJacobianEqualsFullAD) {
  const Scenario sc = paperScenario();
  CoupledAgentModel aerial;
  aerial.robot = makeFloatingBaseManipulator("aerial", defaultAerialManipulatorParams());
  aerial.object.task = aerial.robot.task;
  aerial.c = 0.5;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> r(-0.4, 0.4);
  for (const CoupledAgentModel* a :
       {&sc.agents()[0], static_cast<const CoupledAgentModel*>(&aerial)}) {
    AgentOcpSettings st = sc.settingsOf(0);
    st.Q = Eigen::VectorXd::Constant(2 * a->m(), 0.5);
    st.P = st.Q;
    st.R = Eigen::VectorXd::Constant(a->m(), 0.5);
    st.u_max = Eigen::VectorXd::Constant(a->m(), 10.0);
    st.num_obstacles = 0;
    st.num_other_volumes = 0;
    st.num_attached_volumes = 0;
    st.follower_arm_speed_limits.clear();
    st.follower_q_lower.clear();
    st.follower_q_upper.clear();
    st.follower_models.clear();
    st.follower_u_max.clear();
    st.bound_follower_singularity = false;
    AgentOcp ocp(*a, st);
    auto ad = std::make_unique<CoupledAgentDataTpl<AD>>(*a);
    for (int trial = 0; trial < 3; ++trial) {
      VecX<double> x(a->nx());
      for (int i = 0; i < a->nx(); ++i) x(i) = r(rng);
      if (a->nq() == 4) x.head(4) << 0.5, -1.0, 0.7, 0.3;
      VecT<double> u(a->m());
      for (int i = 0; i < a->m(); ++i) u(i) = 10.0 * r(rng);
      VecX<double> f, f_ref;
      MatD fx, fu, A_ref, B_ref;
      ocp.dynamicsJacobian(x, u, f, fx, fu);
      coupledDynamicsDerivatives(*a, *ad, x, u, f_ref, A_ref, B_ref);
      const double scale = 1.0 + A_ref.cwiseAbs().maxCoeff() + B_ref.cwiseAbs().maxCoeff();
      EXPECT_LT((f - f_ref).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + f_ref.cwiseAbs().maxCoeff()));
      EXPECT_LT((fx - A_ref).cwiseAbs().maxCoeff(), 1e-12 * scale) << a->robot.name;
      EXPECT_LT((fu - B_ref).cwiseAbs().maxCoeff(), 1e-12 * scale) << a->robot.name;
      // and the stage map's sensitivities against central differences of integrate()
      Eigen::MatrixXd A, B;
      ocp.stageJacobians(x, u, A, B);
      const double eps = 1e-6;
      for (int c = 0; c < a->nx() + a->m(); ++c) {
        VecX<double> xp = x, xm = x;
        VecT<double> up = u, um = u;
        if (c < a->nx()) {
          xp(c) += eps;
          xm(c) -= eps;
        } else {
          up(c - a->nx()) += eps;
          um(c - a->nx()) -= eps;
        }
        const VecX<double> d = (ocp.integrate(xp, up) - ocp.integrate(xm, um)) / (2.0 * eps);
        const Eigen::VectorXd col =
            c < a->nx() ? Eigen::VectorXd(A.col(c)) : Eigen::VectorXd(B.col(c - a->nx()));
        EXPECT_LT((col - Eigen::VectorXd(d)).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + d.norm()))
            << a->robot.name << " column " << c;
      }
    }
  }
}

// The exact follower rows against the followers' own models, at the paper's start (a consistent
// team at rest): node k's implied joint rows are the follower's configuration, its singularity
// row is det(J_l J_l^T) there, and stage 0's input rows are the wrench u_l whose coupled
// dynamics (eq. coupled dynamics 2) give the follower the object acceleration the leader's own
// dynamics give it under u_0; its rate rows are that wrench minus the one for the leader's
// previous input.
TEST(AgentOcp, ExactFollowerRowsAreTheFollowersOwnKinematicsAndDynamics) {
  const Scenario sc = paperScenario();
  const AgentOcpSettings st = exactFollowerLeader(sc);
  AgentOcp ocp(sc.agents()[0], st);
  fillInput(sc, ocp, 0);
  const int N = st.horizon, m = sc.team().m(), F = sc.team().agents() - 1;
  Eigen::VectorXd w = ocp.initialGuess();
  const VecT<double> u0 = (VecT<double>(m) << 1.5, -0.7, 6.0, 0.4).finished();
  w.segment(ocp.inputIndex(0), m) = u0;
  const VecT<double> u_prev = (VecT<double>(m) << 0.5, 0.3, 5.0, -0.2).finished();
  ocp.input().u_prev = u_prev;
  Eigen::VectorXd g, wl, wh, gl, gh;
  ocp.constraints(w, g);
  ocp.bounds(wl, wh, gl, gh);
  // rows of node 1: [separations | arm rates | joint rows | det rows | det | arm speed]
  const int np = ocp.pathConstraintsPerNode();
  int n_qrows = 0;
  for (const Eigen::VectorXd& lo : st.follower_q_lower)
    for (Eigen::Index j = 0; j < lo.size(); ++j)
      if (std::isfinite(lo(j)) || std::isfinite(st.follower_q_upper[0](j))) ++n_qrows;
  const int r_det = ocp.pathRow(1) + np - 2 - F;  // the followers' det rows
  const int r_q = r_det - n_qrows;
  const int r_rate = r_q - static_cast<int>(st.follower_arm_speed_limits.size());
  int rq = r_q;
  for (int f = 0; f < F; ++f) {
    const CoupledAgentModel& mf = sc.agents()[static_cast<std::size_t>(f + 1)];
    const VecJ<double>& q = sc.q0()[static_cast<std::size_t>(f + 1)];
    for (Eigen::Index j = 0; j < st.follower_q_lower[static_cast<std::size_t>(f)].size(); ++j) {
      if (std::isfinite(st.follower_q_lower[static_cast<std::size_t>(f)](j)) ||
          std::isfinite(st.follower_q_upper[static_cast<std::size_t>(f)](j))) {
        EXPECT_NEAR(g(rq++), q(j), 1e-9) << "follower " << f + 2 << " joint " << j;
      }
    }
    RobotData d(mf.robot);
    forwardKinematics(mf.robot, d, q);
    computeJacobian(mf.robot, d);
    EXPECT_NEAR(g(r_det + f), manipulabilityDeterminant(d), 1e-9) << "follower " << f + 2;
    EXPECT_NEAR(g(r_rate + f), 0.0, 1e-12);  // at rest
    EXPECT_EQ(gl(r_det + f), st.det_eps * (1.0 + st.det_margin));
  }
  // the object acceleration of the leader under u0 and of each follower under its input row
  auto objectAcceleration = [](const CoupledAgentModel& a, const VecX<double>& x,
                               const VecT<double>& u) {
    CoupledAgentData d(a);
    coupledDynamics(a, d, x, u);
    const VecJ<double> qdd = d.xdot.tail(a.nq());
    return VecT<double>(d.grasp.J_iO * VecT<double>(d.robot.J * qdd + d.robot.Jdot_qdot) +
                        d.grasp.Jdot_iO_v);
  };
  const VecT<double> a1 = objectAcceleration(sc.agents()[0], ocp.input().x0, u0);
  const VecT<double> a1_prev = objectAcceleration(sc.agents()[0], ocp.input().x0, u_prev);
  ASSERT_GT(a1.norm(), 0.1);  // the checks below mean something
  ASSERT_GT((a1 - a1_prev).norm(), 0.1);
  // the input rows come last: per follower m wrench rows, then m rate rows
  const int row_fin = ocp.numConstraints() - N * F * 2 * m;
  for (int f = 0; f < F; ++f) {
    const CoupledAgentModel& mf = sc.agents()[static_cast<std::size_t>(f + 1)];
    VecX<double> xf = VecX<double>::Zero(mf.nx());
    xf.head(mf.nq()) = sc.q0()[static_cast<std::size_t>(f + 1)];
    const int r = row_fin + f * 2 * m;
    const VecT<double> ul = g.segment(r, m);
    const VecT<double> dul = g.segment(r + m, m);
    EXPECT_LT((objectAcceleration(mf, xf, ul) - a1).cwiseAbs().maxCoeff(), 1e-9)
        << "follower " << f + 2;
    EXPECT_LT((objectAcceleration(mf, xf, VecT<double>(ul - dul)) - a1_prev).cwiseAbs().maxCoeff(),
              1e-9)
        << "follower " << f + 2;
    const auto uf = static_cast<std::size_t>(f);
    for (int c = 0; c < m; ++c) {
      EXPECT_NEAR(gh(r + c), 0.95 * st.follower_u_max[uf](c), 1e-12);
      EXPECT_NEAR(gl(r + c), -gh(r + c), 1e-12);
      EXPECT_NEAR(gh(r + m + c), 0.95 * st.dt * st.follower_du_max[uf], 1e-12);
      EXPECT_NEAR(gl(r + m + c), -gh(r + m + c), 1e-12);
    }
  }
}

// With the exact follower rows, the leader's rows of its followers' volumes against the
// obstacles place each follower at its own configuration for the planned object pose (inverse
// kinematics from its measured one), the follower's own obstacle rows: not its volumes frozen in
// the object frame at the start, which a follower whose arm folds as the object moves leaves
// behind (generated seed 29 under sqp: follower 3 could not follow the leader's plans past an
// obstacle, and follower 2 was carried to an arm speed of 1.24 against 1).
TEST(AgentOcp, ExactFollowerVolumesAreTheFollowersOwnAtThePlannedPose) {
  const Scenario sc = paperScenario();
  const AgentOcpSettings st = exactFollowerLeader(sc);
  ASSERT_GT(st.num_attached_volumes, 0);
  AgentOcp ocp(sc.agents()[0], st);
  fillInput(sc, ocp, 0);
  AgentOcpSettings frozen_st = st;  // the same leader without the exact rows
  frozen_st.follower_models.clear();
  frozen_st.bound_follower_singularity = false;
  frozen_st.follower_u_max.clear();
  frozen_st.follower_du_max.clear();
  AgentOcp frozen(sc.agents()[0], frozen_st);
  fillInput(sc, frozen, 0);
  const CoupledAgentModel& a0 = sc.agents()[0];
  const int n = a0.nq(), F = sc.team().agents() - 1;
  Eigen::VectorXd w = ocp.initialGuess();
  VecJ<double> q1 = sc.q0()[0];
  q1(0) += 0.3;   // the base forward
  q1(2) += 0.15;  // the arm turned: the object pose moves and tilts
  w.segment(ocp.stateIndex(1), n) = q1;
  Eigen::VectorXd g, gf;
  ocp.constraints(w, g);
  frozen.constraints(w, gf);
  // the planned object pose at node 1
  CoupledAgentData cd(a0);
  computeCoupledTerms(a0, cd, q1, VecJ<double>::Zero(n));
  const Eigen::Vector3d p_O = cd.grasp.p_O;
  const Eigen::Matrix3d R_O = cd.grasp.R_O;
  const std::vector<Ellipsoid>& obs = sc.obstacles();
  ASSERT_FALSE(obs.empty());
  // node 1's rows: the leader's volumes, the object, then the carried robots' volumes
  RobotData d0(a0.robot);
  forwardKinematics(a0.robot, d0, q1);
  std::array<WorldEllipsoid<double>, kMaxVolumes> v0;
  const int nv0 = agentVolumes(a0.robot, d0, v0);
  int r = ocp.pathRow(1) + (nv0 + 1) * static_cast<int>(obs.size());
  double largest_change = 0.0;
  for (int f = 0; f < F; ++f) {
    const CoupledAgentModel& mf = sc.agents()[static_cast<std::size_t>(f + 1)];
    RobotData df(mf.robot);
    const IkResult ik = inverseKinematics(mf.robot, mf.object, mf.grasp, p_O, R_O,
                                          sc.q0()[static_cast<std::size_t>(f + 1)], df);
    ASSERT_TRUE(ik.converged) << "follower " << f + 2;
    forwardKinematics(mf.robot, df, ik.q);
    std::array<WorldEllipsoid<double>, kMaxVolumes> vf;
    const int nvf = agentVolumes(mf.robot, df, vf);
    for (int v = 0; v < nvf; ++v)
      for (const Ellipsoid& o : obs) {
        const double expected =
            ellipsoidSeparation<double>(vf[static_cast<std::size_t>(v)], toWorld<double>(o));
        EXPECT_NEAR(g(r), expected, 1e-9) << "follower " << f + 2 << " volume " << v;
        largest_change = std::max(largest_change, std::abs(gf(r) - g(r)));
        ++r;
      }
  }
  EXPECT_GT(largest_change, 1e-2);  // the frozen volumes are elsewhere
  // every other row is the frozen leader's (same layout up to the carried volumes)
  for (int rr = ocp.pathRow(1); rr < ocp.pathRow(1) + (nv0 + 1) * static_cast<int>(obs.size());
       ++rr)
    EXPECT_NEAR(g(rr), gf(rr), 1e-12);
}

TEST(AgentOcp, LeaderSolvesFromThePaperStart) {
  const Scenario sc = paperScenario();
  AgentOcp ocp(sc.agents()[0], sc.settingsOf(0));
  fillInput(sc, ocp, 0);
  NlpSolverSettings s = sc.solver();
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

// Recovery mode softens the state constraints the state is outside of, at every node k >= 1;
// inside the set (the paper's start) it softens every state constraint. The initial state, the
// dynamics, the input box and every rate row stay hard. Off (the default), nothing is soft.
TEST(AgentOcp, RecoveryModeSoftensTheStateConstraintsTheStateIsOutsideOf) {
  const Scenario sc = paperScenario();
  AgentOcp ocp(sc.agents()[0], sc.settingsOf(0));
  fillInput(sc, ocp, 0);
  ocp.input().u_prev = ocp.input().u_ref;  // held against gravity: Phi(x_0, u_prev) stays put
  Eigen::VectorXd rho_g, rho_w;
  EXPECT_FALSE(ocp.softPenalties(rho_g, rho_w));
  const double rho = ocp.recoveryPenalty();
  EXPECT_EQ(rho, sc.settingsOf(0).recovery_penalty * std::max(1.0, sc.settingsOf(0).Q.maxCoeff()));
  const int N = sc.settingsOf(0).horizon, nx = ocp.model().nx(), m = ocp.model().m();
  const int np = ocp.pathConstraintsPerNode();
  for (const bool outside : {false, true}) {
    SCOPED_TRACE(outside ? "arm too fast" : "inside");
    if (outside) {  // the arm at 5 times its tightened speed bound, within its joint speeds
      const RobotModel& rob = sc.team().robots[0];
      const double lim = (1.0 - sc.settingsOf(0).speed_margin) * rob.arm_speed_limit;
      ocp.input().x0(4 + 2) = 5.0 * lim / std::sqrt(2.0);
      ocp.input().x0(4 + 3) = -5.0 * lim / std::sqrt(2.0);
    }
    ocp.setRecovery(true);
    ASSERT_TRUE(ocp.softPenalties(rho_g, rho_w));
    ASSERT_EQ(rho_g.size(), ocp.numConstraints());
    ASSERT_EQ(rho_w.size(), ocp.numVariables());
    for (int k = 0; k <= N; ++k) {
      for (int c = 0; c < m && k < N; ++c) EXPECT_EQ(rho_w(ocp.inputIndex(k) + c), 0.0);
      for (int i = 0; i < nx; ++i) {
        const double v = rho_w(ocp.stateIndex(k) + i);
        if (k == 0) {
          EXPECT_EQ(v, 0.0);
        } else if (!outside) {
          EXPECT_EQ(v, rho);
        } else {
          // the joint speeds of the arm exceed their bounds too (3.5 rad/s)
          const bool arm_speed =
              i >= 4 &&
              std::abs(ocp.input().x0(i)) >
                  (1.0 - sc.settingsOf(0).speed_margin) *
                      sc.team().robots[0].joints[static_cast<std::size_t>(i - 4)].velocity_limit;
          EXPECT_EQ(v, arm_speed ? rho : 0.0) << "state " << i;
        }
      }
    }
    // initial state, dynamics and rate rows hard
    for (int r = 0; r < ocp.pathRow(1); ++r) EXPECT_EQ(rho_g(r), 0.0) << "row " << r;
    // path rows: inside, all soft; outside, the arm-speed row (the last) soft and the
    // clearances (the first rows: the agent's volumes against the obstacle, which it clears)
    // hard; the rows of the followers the fast arm drags along may be soft too
    for (int k = 1; k <= N; ++k)
      for (int p = 0; p < np; ++p) {
        const double v = rho_g(ocp.pathRow(k) + p);
        EXPECT_TRUE(v == 0.0 || v == rho) << v;
        if (!outside || p == np - 1) {
          EXPECT_EQ(v, rho) << k << " " << p;
        }
        if (outside && p < 3) {
          EXPECT_EQ(v, 0.0) << k << " " << p;
        }
      }
    ocp.setRecovery(false);
    EXPECT_FALSE(ocp.softPenalties(rho_g, rho_w));
  }
}

// the largest violation of the leader's arm-speed row sum alpha_dot^2 <= lim^2 at each node
std::vector<double> armSpeedViolations(AgentOcp& ocp, const Eigen::VectorXd& w) {
  Eigen::VectorXd wl, wh, gl, gh, g;
  ocp.bounds(wl, wh, gl, gh);
  ocp.constraints(w, g);
  std::vector<double> v;
  const int r_arm = ocp.pathConstraintsPerNode() - 1;  // the last path row of a node
  for (int k = 1; k <= ocp.settings().horizon; ++k) {
    const int r = ocp.pathRow(k) + r_arm;
    v.push_back(std::max(0.0, std::sqrt(g(r)) - std::sqrt(gh(r))));
  }
  return v;
}

// The leader measured with its arm at 5 times its tightened speed bound: no input within the
// box and the rate bound slows it down by one node, so every hard solve is infeasible (at 3
// times it still is feasible: the arm brakes within 0.1 s). In
// recovery mode Ipopt and the SQP solve it (the same solution), the plan keeps the input box,
// the stage-0 rate bound and the dynamics, and its arm-speed violation falls along the
// horizon, back into the set.
TEST(AgentOcp, RecoveryModeSolvesFromOutsideTheTightenedSetAndMovesBackIntoIt) {
  const Scenario sc = paperScenario();
  AgentOcp ocp(sc.agents()[0], sc.settingsOf(0));
  fillInput(sc, ocp, 0);
  const RobotModel& rob = sc.team().robots[0];
  const int n = rob.nq();
  const double lim = (1.0 - sc.settingsOf(0).speed_margin) * rob.arm_speed_limit;
  for (int a : rob.arm_joints)
    ocp.input().x0(n + a) =
        5.0 * lim / std::sqrt(static_cast<double>(rob.arm_joints.size())) * (a == 2 ? 1.0 : -1.0);
  ocp.updateInputReference();
  NlpPoint start;
  start.w = ocp.initialGuess();
  NlpSolverSettings is = sc.solver();
  is.tolerance = 1e-10;
  is.constraint_tolerance = 1e-10;
  is.max_cpu_time_s = 30.0;
  is.max_iterations = 1000;
  IpoptSolver ipopt(is);
  SqpSettings ss;
  ss.max_iterations = 300;
  SqpSolver sqp(ss);
  const NlpSolveResult hard = sqp.solve(ocp, start);
  EXPECT_FALSE(hard.ok() && hard.constraint_violation <= 1e-6)
      << toString(hard.status) << " violation " << hard.constraint_violation;
  ocp.setRecovery(true);
  const NlpSolveResult a = ipopt.solve(ocp, start);
  const NlpSolveResult b = sqp.solve(ocp, start);
  ocp.setRecovery(false);
  for (const NlpSolveResult* r : {&a, &b}) {
    SCOPED_TRACE(r == &a ? "ipopt" : "sqp");
    ASSERT_TRUE(r->ok()) << toString(r->status) << " after " << r->iterations;
    EXPECT_LT(r->hard_violation, 1e-6);
    EXPECT_GT(r->soft_violation, 0.01);
    const Eigen::VectorXd& w = r->point.w;
    const int N = sc.settingsOf(0).horizon, m = ocp.model().m();
    for (int k = 0; k < N; ++k)
      EXPECT_LE(w.segment(ocp.inputIndex(k), m).cwiseAbs().maxCoeff(), 8.5 + 1e-6) << k;
    EXPECT_LE((w.segment(ocp.inputIndex(0), m) - ocp.input().u_prev).cwiseAbs().maxCoeff(),
              sc.settingsOf(0).du_max * sc.settingsOf(0).dt + 1e-6);
    const std::vector<double> v = armSpeedViolations(ocp, w);
    EXPECT_GT(v.front(), 0.05);  // node 1 cannot be back yet
    for (std::size_t k = 1; k < v.size(); ++k) EXPECT_LE(v[k], v[k - 1] + 1e-6) << "node " << k;
    EXPECT_LT(v.back(), 0.5 * v.front());
    RecordProperty(r == &a ? "ipopt_arm_violation_first_last" : "sqp_arm_violation_first_last",
                   std::to_string(v.front()) + " " + std::to_string(v.back()));
  }
  EXPECT_LT((a.point.w - b.point.w).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_NEAR(a.soft_violation, b.soft_violation, 1e-6);
}

// Exactness: from the paper's start (inside the set) the recovery solution is the hard one.
TEST(AgentOcp, RecoveryModeGivesTheHardSolutionWhenThatIsFeasible) {
  const Scenario sc = paperScenario();
  for (int agent : {0, 1}) {
    SCOPED_TRACE("agent " + std::to_string(agent + 1));
    AgentOcp ocp(sc.agents()[static_cast<std::size_t>(agent)], sc.settingsOf(agent));
    fillInput(sc, ocp, agent);
    NlpPoint start;
    start.w = ocp.initialGuess();
    SqpSettings ss;
    ss.max_iterations = 300;
    SqpSolver sqp(ss);
    const NlpSolveResult hard = sqp.solve(ocp, start);
    ASSERT_EQ(hard.status, SolveStatus::kSolved);
    ASSERT_LT(hard.constraint_violation, 1e-8);
    ocp.setRecovery(true);
    const NlpSolveResult soft = sqp.solve(ocp, start);
    ocp.setRecovery(false);
    ASSERT_EQ(soft.status, SolveStatus::kSolved);
    EXPECT_LT(soft.soft_violation, 1e-8);
    EXPECT_LT((soft.point.w - hard.point.w).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_NEAR(soft.objective, hard.objective, 1e-8 * (1.0 + std::abs(hard.objective)));
  }
}

// soft_follower_inputs: the leader's rows of its followers' inputs and input rates soft in every
// solve (an exact L1 penalty on those rows alone, follower_input_penalty); the hard solution when
// that is feasible, and a
// usable plan with those rows violated when it is not (a follower that cannot hold its share)
TEST(AgentOcp, SoftFollowerInputRowsGiveTheHardPlanWhenFeasibleAndAPlanWhenNot) {
  const Scenario sc = paperScenario();
  AgentOcpSettings st = exactFollowerLeader(sc);
  const int N = st.horizon, m = sc.team().m(), F = sc.team().agents() - 1;
  Eigen::VectorXd rho_g, rho_w;
  {
    AgentOcp hard(sc.agents()[0], st);
    EXPECT_FALSE(hard.softPenalties(rho_g, rho_w));
  }
  st.soft_follower_inputs = true;
  AgentOcp ocp(sc.agents()[0], st);
  // held against gravity (u_prev = u_ref): the hard problem is feasible from the paper's start
  auto start = [&](AgentOcp& o) {
    fillInput(sc, o, 0);
    o.input().u_prev = o.input().u_ref;
  };
  start(ocp);
  ASSERT_TRUE(ocp.softPenalties(rho_g, rho_w));
  ASSERT_EQ(rho_g.size(), ocp.numConstraints());
  ASSERT_EQ(rho_w.size(), ocp.numVariables());
  EXPECT_EQ(rho_w.cwiseAbs().maxCoeff(), 0.0);
  // the input rows come last (the paper's robots have no effort limits): m wrench and m rate
  // rows per follower and stage, each soft with the recovery penalty, every other row hard
  const int row_fin = ocp.numConstraints() - N * F * 2 * m;
  EXPECT_EQ(rho_g.head(row_fin).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(rho_g.tail(N * F * 2 * m).minCoeff(), ocp.followerInputPenalty());
  EXPECT_EQ(rho_g.tail(N * F * 2 * m).maxCoeff(), ocp.followerInputPenalty());
  EXPECT_DOUBLE_EQ(ocp.followerInputPenalty(),
                   ocp.recoveryPenalty() * st.follower_input_penalty / st.recovery_penalty);
  EXPECT_LT(ocp.followerInputPenalty(), ocp.recoveryPenalty());  // 100 against 1e3 relative
  // in recovery mode they keep the recovery penalty
  ocp.setRecovery(true);
  ASSERT_TRUE(ocp.softPenalties(rho_g, rho_w));
  EXPECT_EQ(rho_g.tail(N * F * 2 * m).minCoeff(), ocp.recoveryPenalty());
  ocp.setRecovery(false);

  NlpPoint w0;
  w0.w = ocp.initialGuess();
  SqpSettings ss;
  ss.max_iterations = 300;
  SqpSolver sqp(ss);
  AgentOcp hard(sc.agents()[0], exactFollowerLeader(sc));
  start(hard);
  const NlpSolveResult rh = sqp.solve(hard, w0);
  ASSERT_EQ(rh.status, SolveStatus::kSolved);
  const NlpSolveResult rs = sqp.solve(ocp, w0);
  ASSERT_EQ(rs.status, SolveStatus::kSolved);
  EXPECT_LT(rs.soft_violation, 1e-8);
  EXPECT_LT((rs.point.w - rh.point.w).cwiseAbs().maxCoeff(), 1e-6);

  // followers too weak to hold their share against gravity (|f_z| <= 1 N): no hard plan exists
  for (Eigen::VectorXd& um : st.follower_u_max) um(2) = 1.0;
  AgentOcp weak_hard(sc.agents()[0], [&] {
    AgentOcpSettings h = st;
    h.soft_follower_inputs = false;
    return h;
  }());
  start(weak_hard);
  const NlpSolveResult rwh = sqp.solve(weak_hard, w0);
  EXPECT_TRUE(!rwh.ok() || rwh.constraint_violation > 1e-6) << toString(rwh.status);
  AgentOcp weak(sc.agents()[0], st);
  start(weak);
  const NlpSolveResult rw = sqp.solve(weak, w0);
  EXPECT_TRUE(rw.ok()) << toString(rw.status) << ", hard violation " << rw.hard_violation;
  EXPECT_LT(rw.hard_violation, 1e-6);
  EXPECT_GT(rw.soft_violation, 0.1);  // the followers' f_z rows
  EXPECT_GT(rw.constraint_violation, 0.1);
}

}  // namespace
}  // namespace cotrans

namespace cotrans {
namespace {

// the quasi-infinite-horizon terminal weight solves the discrete Riccati equation of the
// linearized leader at its goal equilibrium
TEST(AgentOcp, LqrTerminalWeightSolvesTheRiccatiEquation) {
  const Scenario sc = paperScenario();
  AgentOcp ocp(sc.agents()[0], sc.settingsOf(0));
  VecX<double> xg = VecX<double>::Zero(8);
  xg.head(4) = test::paperTeam().q_goal[0];
  ocp.input().x0 = xg;
  ocp.input().x_des = sc.x_des();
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
  auto ad = std::make_unique<CoupledAgentDataTpl<AD>>(sc.agents()[0]);
  VecT<double> xo, vo;
  MatD dx, dv;
  objectStateDerivatives(sc.agents()[0], *ad, xg, xo, vo, dx, dv);
  Eigen::MatrixXd T(8, 8);
  T.topRows(4) = dx;
  T.bottomRows(4) = dv;
  const Eigen::MatrixXd Ae = T * A * T.inverse(), Be = T * B;
  const Eigen::MatrixXd Qd = 0.1 * Eigen::MatrixXd(sc.settingsOf(0).Q.asDiagonal());
  const Eigen::MatrixXd Rd = 0.1 * Eigen::MatrixXd(sc.settingsOf(0).R.asDiagonal());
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

// a floating-base leader (n_i = 9 > m = 6): the terminal weight is the LQR cost-to-go of the
// object's error dynamics with the redundant motion held (A_e = T A T^+), and it stabilizes them
TEST(AgentOcp, LqrTerminalWeightOfARedundantFloatingBaseLeader) {
  const Scenario sc = loadScenarioFile(COTRANS_SOURCE_DIR "/scenarios/aerial.yaml");
  const CoupledAgentModel& a = sc.agents()[0];
  ASSERT_EQ(a.nq(), 9);
  ASSERT_EQ(a.m(), 6);
  AgentOcp ocp(a, sc.settingsOf(0));
  VecX<double> xg = VecX<double>::Zero(a.nx());
  xg.head(9) = sc.q0()[0];  // any equilibrium configuration: the start, at rest
  ocp.input().x0 = xg;
  ocp.input().x_des = sc.x_des();
  ocp.updateInputReference();
  const VecT<double> ug = ocp.input().u_ref;
  EXPECT_LT((ocp.integrate(xg, ug) - xg).norm(), 1e-9);
  const Eigen::MatrixXd P = lqrTerminalWeight(ocp, xg, ug);
  ASSERT_EQ(P.rows(), 12);
  ASSERT_EQ(P.cols(), 12);
  EXPECT_LT((P - P.transpose()).norm(), 1e-9 * P.norm());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P).eigenvalues().minCoeff(), 0.0);
  Eigen::MatrixXd A, B;
  ocp.stageJacobians(xg, ug, A, B);
  auto ad = std::make_unique<CoupledAgentDataTpl<AD>>(a);
  VecT<double> xo, vo;
  MatD dx, dv;
  objectStateDerivatives(a, *ad, xg, xo, vo, dx, dv);
  Eigen::MatrixXd T(12, 18);
  T.topRows(6) = dx;
  T.bottomRows(6) = dv;
  const Eigen::MatrixXd Tp = T.completeOrthogonalDecomposition().pseudoInverse();
  const Eigen::MatrixXd Ae = T * A * Tp, Be = T * B;
  const Eigen::MatrixXd Qd = sc.dt() * Eigen::MatrixXd(sc.settingsOf(0).Q.asDiagonal());
  const Eigen::MatrixXd Rd = sc.dt() * Eigen::MatrixXd(sc.settingsOf(0).R.asDiagonal());
  const Eigen::MatrixXd res =
      Qd + Ae.transpose() * P * Ae -
      Ae.transpose() * P * Be * (Rd + Be.transpose() * P * Be).inverse() * Be.transpose() * P * Ae -
      P;
  EXPECT_LT(res.norm(), 1e-8 * P.norm());
  const Eigen::MatrixXd K = (Rd + Be.transpose() * P * Be).inverse() * Be.transpose() * P * Ae;
  EXPECT_LT((Ae - Be * K).eigenvalues().cwiseAbs().maxCoeff(), 1.0);
}

}  // namespace
}  // namespace cotrans
