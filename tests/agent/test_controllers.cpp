// Agent controllers: the safe fallback when solves fail, a follower given a leader plan it
// cannot follow, and the centralized controller's fallback.
#include <array>
#include <cmath>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "cotrans/agent/agent_controller.hpp"
#include "cotrans/agent/centralized_controller.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/solver/ipopt_solver.hpp"
#include "cotrans/solver/sqp_solver.hpp"

namespace cotrans {
namespace {

// a solver that always fails (as Ipopt does on a numerical error), counting its calls
class FailingSolver final : public NlpSolver {
 public:
  explicit FailingSolver(int* calls) : calls_(calls) {}
  std::string name() const override { return "failing"; }
  NlpSolveResult solve(Nlp& /*nlp*/, const NlpPoint& start) override {
    ++*calls_;
    NlpSolveResult r;
    r.status = SolveStatus::kError;
    r.point = start;
    r.constraint_violation = 1.0;
    return r;
  }

 private:
  int* calls_;
};

// solves with the wrapped solver for the first `good` calls, then fails
class FailAfter final : public NlpSolver {
 public:
  FailAfter(std::unique_ptr<NlpSolver> inner, int good) : inner_(std::move(inner)), good_(good) {}
  std::string name() const override { return "fail-after"; }
  NlpSolveResult solve(Nlp& nlp, const NlpPoint& start) override {
    if (good_-- > 0) return inner_->solve(nlp, start);
    NlpSolveResult r;
    r.status = SolveStatus::kInfeasible;
    r.point = start;
    r.constraint_violation = 1.0;
    return r;
  }

 private:
  std::unique_ptr<NlpSolver> inner_;
  int good_;
};

TEST(Fallback, BrakingInputOpposesTheVelocityWithinTheBounds) {
  const Eigen::VectorXd u_max = Eigen::VectorXd::Constant(4, 8.5);
  VecT<double> u_g(4), v(4), u_prev(4);
  u_g << 0.0, 0.0, 4.0, 0.0;
  v << 0.5, -0.2, 0.0, 0.1;
  u_prev = u_g;
  const VecT<double> u = brakingInput(u_g, v, u_prev, u_max, 4.0, 5.0);
  EXPECT_NEAR(u(0), -2.5, 1e-12);
  EXPECT_NEAR(u(1), 1.0, 1e-12);
  EXPECT_NEAR(u(2), 4.0, 1e-12);
  EXPECT_LT(u.dot(v), u_g.dot(v));  // removes power
  // saturation and the rate bound
  v << 10.0, 0.0, 0.0, 0.0;
  const VecT<double> us = brakingInput(u_g, v, u_prev, u_max, 1.0, 5.0);
  EXPECT_NEAR(us(0), -1.0, 1e-12);  // rate-limited from 0
  const VecT<double> ub = brakingInput(u_g, v, u_g, u_max, 1e9, 5.0);
  EXPECT_NEAR(ub(0), -8.5, 1e-12);  // saturated
}

// The brake's safety filter: the nearest input to u_b within the rows C du <= d and the box,
// against closed-form answers: one half-plane (the projection onto it), two (their corner), a
// row the box cuts off (as close as the box allows, and reported violated), and none violated.
// a solve is usable by its hard rows: softened rows (the leader's followers' input rows with
// soft_follower_inputs) may be violated; a solver that sets only constraint_violation is judged
// by it
TEST(Fallback, UsableSolveJudgesTheHardRowsAndLeavesTheSoftOnesOut) {
  NlpSolveResult r;
  r.status = SolveStatus::kSolved;
  r.violation_tolerance = 1e-6;
  EXPECT_TRUE(usableSolve(r));
  r.constraint_violation = 1e-3;  // no soft rows, hard_violation left unset
  EXPECT_FALSE(usableSolve(r));
  r.soft_violation = 1e-3;  // the violation is the soft rows'
  r.hard_violation = 1e-9;
  EXPECT_TRUE(usableSolve(r));
  r.hard_violation = 1e-5;  // and a hard row's too
  EXPECT_FALSE(usableSolve(r));
  r.hard_violation = 1e-9;
  r.inequality_violation = 1.0;  // a hard inequality beyond its tolerance
  r.inequality_tolerance = 1e-2;
  EXPECT_FALSE(usableSolve(r));
  r.inequality_violation = 0.0;
  r.status = SolveStatus::kInfeasible;
  EXPECT_FALSE(usableSolve(r));
  r.status = SolveStatus::kMaxIterations;
  EXPECT_TRUE(usableSolve(r));
}

TEST(Fallback, NearestSafeInputProjectsOntoTheRowsWithinTheBox) {
  VecT<double> u_b(2), lo(2), hi(2);
  u_b << 1.0, 2.0;
  lo << -5.0, -5.0;
  hi << 5.0, 5.0;
  double v = 0.0, vb = 0.0;
  // u_x + u_y <= 1 (du_x + du_y <= -2): the projection of u_b onto the line, (0, 1)
  Eigen::MatrixXd C(1, 2);
  C << 1.0, 1.0;
  Eigen::VectorXd d(1);
  d << -2.0;
  VecT<double> u = nearestSafeInput(C, d, u_b, lo, hi, 200, v, vb);
  EXPECT_NEAR(u(0), 0.0, 1e-9);
  EXPECT_NEAR(u(1), 1.0, 1e-9);
  EXPECT_NEAR(vb, 2.0 / std::sqrt(2.0), 1e-12);
  EXPECT_LT(v, 1e-9);
  // and u_x >= 0.5 (-du_x <= -0.5): the corner (0.5, 0.5)
  Eigen::MatrixXd C2(2, 2);
  C2 << 1.0, 1.0, -1.0, 0.0;
  Eigen::VectorXd d2(2);
  d2 << -2.0, 0.5;
  u = nearestSafeInput(C2, d2, u_b, lo, hi, 1000, v, vb);
  EXPECT_NEAR(u(0), 0.5, 1e-6);
  EXPECT_NEAR(u(1), 0.5, 1e-6);
  EXPECT_LT(v, 1e-6);
  // u_x <= -8 is outside the box: u_x goes to the box's -5, the row stays violated by 3
  Eigen::MatrixXd C3(1, 2);
  C3 << 1.0, 0.0;
  Eigen::VectorXd d3(1);
  d3 << -9.0;
  u = nearestSafeInput(C3, d3, u_b, lo, hi, 200, v, vb);
  EXPECT_NEAR(u(0), -5.0, 1e-9);
  EXPECT_NEAR(u(1), 2.0, 1e-9);
  EXPECT_NEAR(v, 3.0, 1e-9);
  EXPECT_NEAR(vb, 9.0, 1e-12);
  // nothing violated: u_b itself
  d << 10.0;
  u = nearestSafeInput(C, d, u_b, lo, hi, 200, v, vb);
  EXPECT_EQ(u, u_b);
  EXPECT_EQ(vb, 0.0);
}

TEST(Fallback, ShiftPlanMovesEveryStageForward) {
  // N = 2, nx = 2, nu = 1: w = [x0 x0 u0 x1 x1 u1 x2 x2]
  Eigen::VectorXd w(8);
  w << 1, 2, 3, 4, 5, 6, 7, 8;
  const Eigen::VectorXd s = shiftPlan(w, 2, 2, 1);
  Eigen::VectorXd expect(8);
  expect << 4, 5, 6, 7, 8, 6, 7, 8;
  EXPECT_EQ(s, expect);
}

// Every solve of every agent fails while the team moves: the agents first follow their last
// plans, then brake; the team comes to rest with every input inside its bounds.
TEST(Fallback, TeamWhoseSolvesAllFailBrakesToRestWithinTheBounds) {
  const Scenario sc = paperScenario();
  const TeamModel& team = sc.team();
  const int N = team.agents();
  std::vector<std::unique_ptr<AgentController>> ctrl;
  std::vector<int> calls(static_cast<std::size_t>(N), 0);
  for (int i = 0; i < N; ++i) {
    AgentOcpSettings st = i == 0 ? sc.settingsOf(0) : sc.settingsOf(1);
    st.recovery = true;  // the recovery solve is tried, and fails too
    ctrl.push_back(std::make_unique<AgentController>(
        i, sc.agents()[static_cast<std::size_t>(i)], st,
        std::make_unique<FailingSolver>(&calls[static_cast<std::size_t>(i)])));
  }
  TeamData td(team);
  Eigen::VectorXd x = teamState(team, sc.q0());
  VecT<double> v0(4);
  v0 << 0.3, 0.0, 0.0, 0.0;  // the object moves at 0.3 m/s along x
  teamSetObjectVelocity(team, td, x, v0);
  std::vector<VecT<double>> u(static_cast<std::size_t>(N), VecT<double>::Zero(4));
  // the previous inputs: those that hold the team still against gravity
  for (int i = 0; i < N; ++i) {
    AgentOcp& ocp = ctrl[static_cast<std::size_t>(i)]->ocp();
    ocp.input().x0 = x.segment(team.stateOffset(i), 8);
    ocp.updateInputReference();
    u[static_cast<std::size_t>(i)] = ocp.input().u_ref;
  }
  Eigen::VectorXd tau(team.nu());
  const double rate_step = sc.settingsOf(0).du_max * sc.dt();
  for (int j = 0; j < 30; ++j) {
    for (int i = 0; i < N; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      AgentOcp& ocp = ctrl[ui]->ocp();
      ocp.input().x0 = x.segment(team.stateOffset(i), 8);
      ocp.input().u_prev = u[ui];
      const AgentStepResult r = ctrl[ui]->step();
      ASSERT_TRUE(r.fallback);
      EXPECT_EQ(r.fallback_kind, FallbackKind::kBrake);
      EXPECT_LE(r.u.cwiseAbs().maxCoeff(), 8.5 + 1e-12);
      EXPECT_LE((r.u - u[ui]).cwiseAbs().maxCoeff(), rate_step + 1e-12);
      u[ui] = r.u;
    }
    for (int s = 0; s < 100; ++s) {
      for (int i = 0; i < N; ++i) {
        const auto ui = static_cast<std::size_t>(i);
        RobotData& rd = td.robot[ui];
        forwardKinematics(team.robots[ui], rd, x.segment(team.stateOffset(i), 4));
        computeJacobian(team.robots[ui], rd);
        tau.segment(team.inputOffset(i), 4) = jointTorque(rd, u[ui]);
      }
      ASSERT_NO_THROW(teamStepRK4(team, td, x, tau, 1e-3));
    }
  }
  // each sample: the hard solve and the recovery solve (AgentOcpSettings::recovery), both failing
  for (int i = 0; i < N; ++i) EXPECT_EQ(calls[static_cast<std::size_t>(i)], 2 * 30);
  // at rest: the object's and every joint's speed
  GraspKinematicsTpl<double> g;
  RobotData& r0 = td.robot[0];
  forwardKinematics(team.robots[0], r0, x.segment(0, 4));
  computeJacobian(team.robots[0], r0);
  computeGraspKinematics(team.robots[0], team.object, team.grasps[0], r0, x.segment(4, 4), g);
  EXPECT_LT(g.v_O.norm(), 0.01) << g.v_O.transpose();
  for (int i = 0; i < N; ++i)
    EXPECT_LT(x.segment(team.stateOffset(i) + 4, 4).norm(), 0.02) << "agent " << i + 1;
}

// A braking agent transmits the motion it brakes along (issue 16): from the measured state, its
// speed falling linearly to rest at the end of the horizon, the positions integrating it. Before,
// it transmitted x_0 at every node with the present velocity: a leader's followers then tracked
// that velocity, and the team drifted at it while the leader braked.
TEST(Fallback, BrakingLeaderTransmitsAStopAtTheEndOfItsHorizon) {
  const Scenario sc = paperScenario();
  const TeamModel& team = sc.team();
  int calls = 0;
  AgentController leader(0, sc.agents()[0], sc.settingsOf(0),
                         std::make_unique<FailingSolver>(&calls));
  TeamData td(team);
  Eigen::VectorXd x = teamState(team, sc.q0());
  VecT<double> v0(4);
  v0 << 0.3, -0.1, 0.05, 0.0;
  teamSetObjectVelocity(team, td, x, v0);
  AgentOcp& ocp = leader.ocp();
  ocp.input().x0 = x.segment(0, 8);
  ocp.updateInputReference();
  ocp.input().u_prev = ocp.input().u_ref;
  const AgentStepResult r = leader.step();
  ASSERT_EQ(r.fallback_kind, FallbackKind::kBrake);
  const Prediction p = leader.prediction(0, 0.0);
  const int H = sc.settingsOf(0).horizon;
  const double h = sc.dt();
  ASSERT_EQ(static_cast<int>(p.v_O.size()), H + 1);
  ASSERT_EQ(static_cast<int>(p.qd_hat.size()), H + 1);
  EXPECT_LT((p.q_hat[0] - x.segment(0, 4)).norm(), 1e-15);
  EXPECT_LT((p.qd_hat[0] - x.segment(4, 4)).norm(), 1e-15);
  EXPECT_LT((p.v_O[0] - v0).norm(), 1e-12);
  EXPECT_LT(p.qd_hat[static_cast<std::size_t>(H)].norm(), 1e-15);  // at rest at t_N
  EXPECT_LT(p.v_O[static_cast<std::size_t>(H)].norm(), 1e-15);
  for (int k = 0; k < H; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const double fv = 1.0 - static_cast<double>(k + 1) / H;
    EXPECT_NEAR(p.v_O[kk + 1].norm(), fv * v0.norm(), 1e-3) << "node " << k + 1;
    // the object's nodes integrate its velocity (trapezoid, exact for the linear decay of qd;
    // x_O(q) is nonlinear: second order in the step)
    const VecT<double> dx = p.x_O[kk + 1] - p.x_O[kk];
    const VecT<double> mid = 0.5 * h * (p.v_O[kk] + p.v_O[kk + 1]);
    EXPECT_LT((dx - mid).norm(), 2e-3) << "node " << k + 1;
  }
  // after a stall (elapse) the braking motion is stale: x_0 is held, as without one
  leader.elapse(1);
  const Prediction held = leader.prediction(1, 0.1);
  EXPECT_LT((held.qd_hat[static_cast<std::size_t>(H)] - x.segment(4, 4)).norm(), 1e-15);
}

// The centralized controller falls back in the same way.
TEST(Fallback, CentralizedControllerBrakesWhenItsSolveFails) {
  const Scenario sc = paperScenario();
  int calls = 0;
  AgentOcpSettings st = sc.settingsOf(0);
  st.recovery = true;  // the recovery solve is tried, and fails too
  CentralizedController c(sc.team(), sc.agents(), st, std::make_unique<FailingSolver>(&calls));
  TeamData td(sc.team());
  Eigen::VectorXd x = teamState(sc.team(), sc.q0());
  VecT<double> v0(4);
  v0 << 0.0, 0.2, 0.0, 0.0;
  teamSetObjectVelocity(sc.team(), td, x, v0);
  c.ocp().input().X0 = x;
  c.ocp().input().U_prev = Eigen::VectorXd::Zero(12);
  const CentralizedStepResult r = c.step();
  EXPECT_EQ(calls, 2);  // the hard solve and the recovery solve
  EXPECT_TRUE(r.recovery_tried);
  ASSERT_TRUE(r.fallback);
  EXPECT_EQ(r.fallback_kind, FallbackKind::kBrake);
  ASSERT_EQ(r.U.size(), 12);
  EXPECT_LE(r.U.cwiseAbs().maxCoeff(), 8.5);
  // rate-limited from zero towards u_g - k v_O: the y components oppose the motion
  for (int i = 0; i < 3; ++i) EXPECT_LT(r.U(4 * i + 1), 0.0);
}

// follower 2's input at the paper's start: the other agents at their start volumes, the
// leader's plan holding the object still
void fillFollowerAtStart(const Scenario& sc, AgentOcpInput& in) {
  const AgentOcpSettings& st = sc.settingsOf(1);
  in.x0 = VecX<double>::Zero(8);
  in.x0.head(4) = sc.q0()[1];
  in.u_prev = VecT<double>::Zero(4);
  in.x_des = sc.x_des();
  in.obstacles = sc.obstacles();
  in.others.assign(static_cast<std::size_t>(st.horizon + 1), {});
  for (int l : {0, 2}) {
    RobotData d(sc.team().robots[static_cast<std::size_t>(l)]);
    forwardKinematics(sc.team().robots[static_cast<std::size_t>(l)], d,
                      sc.q0()[static_cast<std::size_t>(l)]);
    std::array<WorldEllipsoid<double>, kMaxVolumes> v;
    const int nv = agentVolumes(sc.team().robots[static_cast<std::size_t>(l)], d, v);
    for (auto& k : in.others) k.insert(k.end(), v.begin(), v.begin() + nv);
  }
  CoupledAgentData cd(sc.agents()[0]);
  computeCoupledTerms(sc.agents()[0], cd, sc.q0()[0], VecJ<double>::Zero(4));
  in.ref_x_O.assign(static_cast<std::size_t>(st.horizon + 1), cd.grasp.x_O);
  in.ref_v_O.assign(static_cast<std::size_t>(st.horizon + 1), VecT<double>::Zero(4));
}

// After a good solve, failed solves use the shifted plan while it lasts, then brake.
TEST(Fallback, ShiftedPlanWhileItLastsThenBrake) {
  const Scenario sc = paperScenario();
  const AgentOcpSettings& st = sc.settingsOf(1);
  AgentController c(1, sc.agents()[1], st,
                    std::make_unique<FailAfter>(std::make_unique<IpoptSolver>(sc.solver()), 1));
  fillFollowerAtStart(sc, c.ocp().input());
  const AgentStepResult first = c.step();
  ASSERT_FALSE(first.fallback) << toString(first.solve.status);
  for (int k = 1; k < st.horizon; ++k) {
    const AgentStepResult r = c.step();
    EXPECT_TRUE(r.fallback);
    EXPECT_EQ(r.fallback_kind, FallbackKind::kShiftedPlan) << "sample " << k;
  }
  const AgentStepResult last = c.step();
  EXPECT_TRUE(last.fallback);
  EXPECT_EQ(last.fallback_kind, FallbackKind::kBrake);
  EXPECT_LE(last.u.cwiseAbs().maxCoeff(), 8.5);
}

// The plan the plant's keeper gets: N inputs after a good solve, each inside the input box and
// the first the applied one; fewer as the plan is shifted by failures or aged by a stall;
// none after braking.
TEST(Fallback, PlannedInputsShrinkAsThePlanAgesAndVanishAfterBraking) {
  const Scenario sc = paperScenario();
  const AgentOcpSettings& st = sc.settingsOf(1);
  AgentController c(1, sc.agents()[1], st,
                    std::make_unique<FailAfter>(std::make_unique<IpoptSolver>(sc.solver()), 1));
  fillFollowerAtStart(sc, c.ocp().input());
  EXPECT_TRUE(c.plannedInputs().empty()) << "no plan before the first solve";
  const AgentStepResult first = c.step();
  ASSERT_FALSE(first.fallback);
  std::vector<VecT<double>> plan = c.plannedInputs();
  ASSERT_EQ(static_cast<int>(plan.size()), st.horizon);
  EXPECT_EQ(plan.front(), first.u);
  for (const VecT<double>& u : plan) EXPECT_LE(u.cwiseAbs().maxCoeff(), st.u_max.maxCoeff());
  const VecT<double> u2 = plan[2];
  c.step();  // fails: the plan shifted once
  plan = c.plannedInputs();
  ASSERT_EQ(static_cast<int>(plan.size()), st.horizon - 1);
  c.elapse(1);  // one instant without a step (a stall)
  plan = c.plannedInputs();
  ASSERT_EQ(static_cast<int>(plan.size()), st.horizon - 2);
  EXPECT_EQ(plan.front(), u2) << "u_2 of the first plan, two instants on";
  c.elapse(st.horizon);  // stalled longer than the plan lasts
  EXPECT_TRUE(c.plannedInputs().empty());
  const AgentStepResult r = c.step();  // fails, no plan left
  EXPECT_EQ(r.fallback_kind, FallbackKind::kBrake);
  EXPECT_TRUE(c.plannedInputs().empty());
}

// Follower 2 measured with its arm at 5 times its tightened speed bound (outside the tightened
// set): its hard solve is infeasible. With recovery (opt-in) the controller applies the
// first input of the recovery solve, inside the box and the rate bound, keeps that plan and
// reports kRecovery; without it, it has no plan to shift and brakes.
TEST(Fallback, RecoveryAppliesTheSoftSolveBeforeShiftingOrBraking) {
  const Scenario sc = paperScenario();
  for (const bool use_sqp : {false, true})
    for (const bool recovery : {true, false}) {
      SCOPED_TRACE(std::string(use_sqp ? "sqp" : "ipopt") + (recovery ? " recovery" : " off"));
      AgentOcpSettings st = sc.settingsOf(1);
      st.recovery = recovery;
      std::unique_ptr<NlpSolver> solver;
      // Ipopt's recovery from five times the speed bound takes close to the scenario's 200
      // iterations: with clang -O1 (the sanitizer trees) the rounding differs and it reached
      // the limit. The test is about what the controller does with the soft solve, so Ipopt
      // gets room.
      NlpSolverSettings ipopt_settings = sc.solver();
      ipopt_settings.max_iterations = 1000;
      ipopt_settings.max_cpu_time_s = 60.0;  // (an iteration under ASan costs several times more)
      if (use_sqp)
        solver = std::make_unique<SqpSolver>();
      else
        solver = std::make_unique<IpoptSolver>(ipopt_settings);
      AgentController c(1, sc.agents()[1], st, std::move(solver));
      AgentOcpInput& in = c.ocp().input();
      fillFollowerAtStart(sc, in);
      const RobotModel& rob = sc.team().robots[1];
      const double lim = (1.0 - st.speed_margin) * rob.arm_speed_limit;
      in.x0(4 + 2) = 5.0 * lim / std::sqrt(2.0);
      in.x0(4 + 3) = -5.0 * lim / std::sqrt(2.0);
      in.u_prev = VecT<double>::Zero(4);
      const AgentStepResult r = c.step();
      EXPECT_FALSE(usableSolve(r.solve)) << toString(r.solve.status);
      EXPECT_TRUE(r.fallback);
      EXPECT_EQ(r.recovery_tried, recovery);
      if (recovery) {
        EXPECT_EQ(r.fallback_kind, FallbackKind::kRecovery)
            << toString(r.recovery.status) << " hard violation " << r.recovery.hard_violation;
        EXPECT_TRUE(recoveredSolve(r.recovery));
        EXPECT_GT(r.recovery.soft_violation, 0.01);
        EXPECT_GE(r.solve.solve_time_s, r.recovery.solve_time_s);
        EXPECT_LE(r.u.cwiseAbs().maxCoeff(), 8.5);
        EXPECT_LE(r.u.cwiseAbs().maxCoeff(), st.du_max * st.dt + 1e-12);  // from u_prev = 0
        // the applied input is the plan's first, and the plan is transmitted
        const Prediction p = c.prediction(0, 0.0);
        double s1 = 0.0;
        for (int a : rob.arm_joints) s1 += p.qd_hat[1](a) * p.qd_hat[1](a);
        EXPECT_LT(std::sqrt(s1), 5.0 * lim);  // slowing down
      } else {
        EXPECT_EQ(r.fallback_kind, FallbackKind::kBrake);
      }
    }
}

// A follower given a leader plan it cannot follow (the object 2 m away within T_p = 0.5 s):
// its solve keeps every one of its own constraints, it reports the plan as infeasible, and the
// input it applies is that constrained best effort, inside the bounds.
TEST(FollowerController, ReportsALeaderPlanItCannotFollowAndStaysInsideItsConstraints) {
  const Scenario sc = paperScenario();
  const int i = 1;
  const AgentOcpSettings& st = sc.settingsOf(i);
  NlpSolverSettings ss = sc.solver();
  ss.max_cpu_time_s = 20.0;
  AgentController c(i, sc.agents()[1], st, std::make_unique<IpoptSolver>(ss));
  AgentOcpInput& in = c.ocp().input();
  fillFollowerAtStart(sc, in);
  // the leader's plan: the object along x at 4 m/s, far beyond what the follower can do
  CoupledAgentData cd(sc.agents()[0]);
  computeCoupledTerms(sc.agents()[0], cd, sc.q0()[0], VecJ<double>::Zero(4));
  in.ref_x_O.clear();
  in.ref_v_O.clear();
  for (int k = 0; k <= st.horizon; ++k) {
    VecT<double> xo = cd.grasp.x_O, vo = VecT<double>::Zero(4);
    xo(0) += 4.0 * st.dt * k;
    vo(0) = 4.0;
    in.ref_x_O.push_back(xo);
    in.ref_v_O.push_back(vo);
  }
  const AgentStepResult r = c.step();
  EXPECT_FALSE(r.fallback) << toString(r.solve.status);
  EXPECT_LT(r.solve.constraint_violation, 1e-6);
  EXPECT_TRUE(r.leader_plan_infeasible);
  EXPECT_GT(r.tracking_residual, st.track_tolerance);
  // inside the bounds up to the solver's constraint tolerance (1e-6)
  EXPECT_LE(r.u.cwiseAbs().maxCoeff(), 8.5 + 1e-6);
  EXPECT_LE(r.u.cwiseAbs().maxCoeff(), st.du_max * st.dt + 1e-6);  // rate from u_prev = 0
  // its transmitted plan respects its joint-speed and arm-speed bounds at every node
  const Prediction p = c.prediction(0, 0.0);
  const RobotModel& rob = sc.team().robots[1];
  for (std::size_t k = 1; k < p.qd_hat.size(); ++k) {
    double s2 = 0.0;
    for (int a : rob.arm_joints) s2 += p.qd_hat[k](a) * p.qd_hat[k](a);
    EXPECT_LE(std::sqrt(s2), rob.arm_speed_limit + 1e-6) << "node " << k;
    for (int j = 0; j < 4; ++j)
      EXPECT_LE(std::abs(p.qd_hat[k](j)),
                rob.joints[static_cast<std::size_t>(j)].velocity_limit + 1e-6);
  }
  // the same follower given a plan it can follow does not flag it
  for (int k = 0; k <= st.horizon; ++k) {
    in.ref_x_O[static_cast<std::size_t>(k)] = cd.grasp.x_O;
    in.ref_v_O[static_cast<std::size_t>(k)] = VecT<double>::Zero(4);
  }
  in.u_prev = r.u;
  in.x0 = c.ocp().integrate(in.x0, r.u);
  in.x0.tail(4).setZero();
  in.x0.head(4) = sc.q0()[1];
  AgentController fresh(i, sc.agents()[1], st, std::make_unique<IpoptSolver>(ss));
  fresh.ocp().input() = in;
  fresh.ocp().input().u_prev = VecT<double>::Zero(4);
  const AgentStepResult ok = fresh.step();
  EXPECT_FALSE(ok.fallback);
  EXPECT_FALSE(ok.leader_plan_infeasible) << ok.tracking_residual;
}

}  // namespace
}  // namespace cotrans
