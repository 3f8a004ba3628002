// SQP (full and real-time iterations) against Ipopt: on a point-mass OCP with every kind of row
// (nonlinear dynamics, input-rate rows coupling stages, a nonlinear obstacle, a soft terminal
// set) and on the leader's, the followers' and the centralized problem at the states the paper
// scenario's closed loop visits. Plus the RTI split, the layout checks and heap allocations.
#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "../alloc_counter.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/sim/closed_loop.hpp"
#include "cotrans/solver/ipopt_solver.hpp"
#include "cotrans/solver/sqp_solver.hpp"

namespace cotrans {
namespace {

// A planar point mass with quadratic drag: x = (p, v) in R^4, u = a in R^2,
//   p+ = p + h v,  v+ = v + h (a - c |v| v)            (explicit Euler: nonlinear in v)
// cost sum_k |p_k - goal|^2 + wu |u_k|^2 (+ rho s), rows: x_0 = x0, dynamics, |u_k - u_{k-1}|
// <= du (k >= 1 couples stages), |p_k - c_obs|^2 >= r^2 (k = 1..N), terminal |p_N - goal|^2 <=
// eps (+ s, s >= 0, the soft terminal variable as u_N). Every evaluation writes into the
// caller's vectors without allocating.
class PointMassOcp final : public Nlp {
 public:
  explicit PointMassOcp(int N, bool soft_terminal = true) : N_(N), soft_(soft_terminal) {
    nw_ = (N_ + 1) * 4 + N_ * 2 + (soft_ ? 1 : 0);
    ng_ = 4 + N_ * 4 + N_ * 2 + N_ + 1;
    x0 << 0.0, 0.0, 0.0, 0.0;
    goal << 2.0, 0.3;
    obs << 1.0, -0.25;  // beside the straight path, close enough to bend it: active, and one
                        // local solution (an obstacle on the path would give two)
  }
  Eigen::Vector4d x0;
  Eigen::Vector2d goal, obs;
  Eigen::Vector2d u_prev = Eigen::Vector2d::Zero();
  double h = 0.2, drag = 0.3, wu = 0.05, r_obs = 0.38, du = 1.5, a_max = 2.0, v_max = 1.5;
  double eps = 0.05, rho = 50.0;

  int xi(int k) const { return k * 6; }
  int ui(int k) const { return k * 6 + 4; }
  int si() const { return nw_ - 1; }
  int numVariables() const override { return nw_; }
  int numConstraints() const override { return ng_; }
  void bounds(Eigen::VectorXd& wl, Eigen::VectorXd& wh, Eigen::VectorXd& gl,
              Eigen::VectorXd& gh) const override {
    const double inf = std::numeric_limits<double>::infinity();
    wl.setConstant(nw_, -inf);
    wh.setConstant(nw_, inf);
    for (int k = 0; k < N_; ++k) {
      wl.segment(ui(k), 2).setConstant(-a_max);
      wh.segment(ui(k), 2).setConstant(a_max);
    }
    for (int k = 1; k <= N_; ++k) {
      wl.segment(xi(k) + 2, 2).setConstant(-v_max);
      wh.segment(xi(k) + 2, 2).setConstant(v_max);
    }
    if (soft_) wl(si()) = 0.0;
    gl.setZero(ng_);
    gh.setZero(ng_);
    const int rr = 4 + 4 * N_;
    gl.segment(rr, 2 * N_).setConstant(-du * h);
    gh.segment(rr, 2 * N_).setConstant(du * h);
    gl.segment(rr + 2 * N_, N_).setConstant(r_obs * r_obs);
    gh.segment(rr + 2 * N_, N_).setConstant(inf);
    gl(ng_ - 1) = -inf;
    gh(ng_ - 1) = eps;
  }
  void jacobianStructure(std::vector<int>& r, std::vector<int>& c) const override {
    r.clear();
    c.clear();
    auto add = [&](int a, int b) {
      r.push_back(a);
      c.push_back(b);
    };
    for (int i = 0; i < 4; ++i) add(i, i);
    for (int k = 0; k < N_; ++k) {
      const int r0 = 4 + 4 * k;
      add(r0 + 0, xi(k) + 0), add(r0 + 0, xi(k) + 2), add(r0 + 0, xi(k + 1) + 0);
      add(r0 + 1, xi(k) + 1), add(r0 + 1, xi(k) + 3), add(r0 + 1, xi(k + 1) + 1);
      add(r0 + 2, xi(k) + 2), add(r0 + 2, xi(k) + 3), add(r0 + 2, ui(k) + 0),
          add(r0 + 2, xi(k + 1) + 2);
      add(r0 + 3, xi(k) + 2), add(r0 + 3, xi(k) + 3), add(r0 + 3, ui(k) + 1),
          add(r0 + 3, xi(k + 1) + 3);
    }
    const int rr = 4 + 4 * N_;
    for (int k = 0; k < N_; ++k)
      for (int j = 0; j < 2; ++j) {
        add(rr + 2 * k + j, ui(k) + j);
        if (k > 0) add(rr + 2 * k + j, ui(k - 1) + j);
      }
    for (int k = 1; k <= N_; ++k)
      for (int j = 0; j < 2; ++j) add(rr + 2 * N_ + k - 1, xi(k) + j);
    add(ng_ - 1, xi(N_)), add(ng_ - 1, xi(N_) + 1);
    if (soft_) add(ng_ - 1, si());
  }
  double objective(const Eigen::VectorXd& w) override {
    double f = 0.0;
    for (int k = 0; k <= N_; ++k) {
      const Eigen::Vector2d e = w.segment<2>(xi(k)) - goal;
      f += e.squaredNorm();
      if (k < N_) f += wu * w.segment<2>(ui(k)).squaredNorm();
    }
    return f + (soft_ ? rho * w(si()) : 0.0);
  }
  void objectiveGradient(const Eigen::VectorXd& w, Eigen::VectorXd& g) override {
    g.setZero(nw_);
    for (int k = 0; k <= N_; ++k) {
      g.segment<2>(xi(k)) = 2.0 * (w.segment<2>(xi(k)) - goal);
      if (k < N_) g.segment<2>(ui(k)) = 2.0 * wu * w.segment<2>(ui(k));
    }
    if (soft_) g(si()) = rho;
  }
  void constraints(const Eigen::VectorXd& w, Eigen::VectorXd& g) override {
    g.resize(ng_);
    g.head<4>() = w.head<4>() - x0;
    for (int k = 0; k < N_; ++k) {
      const Eigen::Vector4d x = w.segment<4>(xi(k));
      const Eigen::Vector2d a = w.segment<2>(ui(k));
      const double sp = x.tail<2>().norm();
      Eigen::Vector4d xn;
      xn.head<2>() = x.head<2>() + h * x.tail<2>();
      xn.tail<2>() = x.tail<2>() + h * (a - drag * sp * x.tail<2>());
      g.segment<4>(4 + 4 * k) = xn - w.segment<4>(xi(k + 1));
    }
    const int rr = 4 + 4 * N_;
    for (int k = 0; k < N_; ++k)
      g.segment<2>(rr + 2 * k) =
          w.segment<2>(ui(k)) - (k == 0 ? u_prev : Eigen::Vector2d(w.segment<2>(ui(k - 1))));
    for (int k = 1; k <= N_; ++k)
      g(rr + 2 * N_ + k - 1) = (w.segment<2>(xi(k)) - obs).squaredNorm();
    g(ng_ - 1) = (w.segment<2>(xi(N_)) - goal).squaredNorm() - (soft_ ? w(si()) : 0.0);
  }
  void jacobianValues(const Eigen::VectorXd& w, Eigen::VectorXd& v) override {
    v.resize(
        static_cast<Eigen::Index>(4 + N_ * 14 + (2 * N_ - 1) * 2 + 2 * N_ + 2 + (soft_ ? 1 : 0)));
    int i = 0;
    for (int j = 0; j < 4; ++j) v(i++) = 1.0;
    for (int k = 0; k < N_; ++k) {
      const double vx = w(xi(k) + 2), vy = w(xi(k) + 3);
      const double sp = std::sqrt(vx * vx + vy * vy);
      // d(sp * v)/dv = sp I + v v^T / sp
      const double dxx = sp + (sp > 0 ? vx * vx / sp : 0.0);
      const double dxy = sp > 0 ? vx * vy / sp : 0.0;
      const double dyy = sp + (sp > 0 ? vy * vy / sp : 0.0);
      v(i++) = 1.0, v(i++) = h, v(i++) = -1.0;
      v(i++) = 1.0, v(i++) = h, v(i++) = -1.0;
      v(i++) = 1.0 - h * drag * dxx, v(i++) = -h * drag * dxy, v(i++) = h, v(i++) = -1.0;
      v(i++) = -h * drag * dxy, v(i++) = 1.0 - h * drag * dyy, v(i++) = h, v(i++) = -1.0;
    }
    for (int k = 0; k < N_; ++k)
      for (int j = 0; j < 2; ++j) {
        v(i++) = 1.0;
        if (k > 0) v(i++) = -1.0;
      }
    for (int k = 1; k <= N_; ++k)
      for (int j = 0; j < 2; ++j) v(i++) = 2.0 * (w(xi(k) + j) - obs(j));
    for (int j = 0; j < 2; ++j) v(i++) = 2.0 * (w(xi(N_) + j) - goal(j));
    if (soft_) v(i++) = -1.0;
  }
  bool hessianStructure(std::vector<int>& r, std::vector<int>& c) const override {
    r.clear();
    c.clear();
    for (int k = 0; k <= N_; ++k) {
      for (int j = 0; j < 2; ++j) r.push_back(xi(k) + j), c.push_back(xi(k) + j);
      if (k < N_)
        for (int j = 0; j < 2; ++j) r.push_back(ui(k) + j), c.push_back(ui(k) + j);
    }
    return true;
  }
  /// Hessian of the Lagrangian f + lambda^T g with the curvature of the obstacle and terminal
  /// rows (2 lambda I on the positions), not that of the drag: indefinite where the obstacle's
  /// multiplier is active, so the SQP runs with project_hessian.
  void hessianValues(const Eigen::VectorXd&, double of, const Eigen::VectorXd& lam,
                     Eigen::VectorXd& v) override {
    v.resize(static_cast<Eigen::Index>((N_ + 1) * 2 + N_ * 2));
    const int rr = 4 + 4 * N_ + 2 * N_;
    int i = 0;
    for (int k = 0; k <= N_; ++k) {
      double hp = 2.0 * of;
      if (lam.size() == ng_) {
        if (k >= 1) hp += 2.0 * lam(rr + k - 1);
        if (k == N_) hp += 2.0 * lam(ng_ - 1);
      }
      v(i++) = hp, v(i++) = hp;
      if (k < N_) v(i++) = 2.0 * wu * of, v(i++) = 2.0 * wu * of;
    }
  }
  /// The explicit Euler step of stage k (as the dynamics rows read it); off when
  /// provide_transition is false.
  bool stageTransition(int k, const Eigen::VectorXd& w, Eigen::VectorXd& phi) override {
    if (!provide_transition || k < 0 || k >= N_) return false;
    const Eigen::Vector4d x = w.segment<4>(xi(k));
    const Eigen::Vector2d v = x.tail<2>();
    phi.resize(4);
    phi.head<2>() = x.head<2>() + h * v;
    phi.tail<2>() = v + h * (w.segment<2>(ui(k)) - drag * v.norm() * v);
    return true;
  }
  bool provide_transition = true;
  /// Soft rows and bounds (Nlp::softPenalties): none while soft_g is empty.
  Eigen::VectorXd soft_g, soft_w;
  bool softPenalties(Eigen::VectorXd& rho_g, Eigen::VectorXd& rho_w) const override {
    if (soft_g.size() == 0) return false;
    rho_g = soft_g;
    rho_w = soft_w;
    return true;
  }
  int obstacleRow(int k) const { return 4 + 4 * N_ + 2 * N_ + k - 1; }
  int rateRow(int k) const { return 4 + 4 * N_ + 2 * k; }
  bool ocpLayout(OcpLayout& l) const override {
    l.N = N_;
    l.x_start.clear(), l.x_size.assign(static_cast<std::size_t>(N_ + 1), 4);
    l.u_start.clear(), l.u_size.assign(static_cast<std::size_t>(N_ + 1), 2);
    for (int k = 0; k <= N_; ++k) {
      l.x_start.push_back(xi(k));
      l.u_start.push_back(k < N_ ? ui(k) : si());
    }
    l.u_size.back() = soft_ ? 1 : 0;
    l.init_row = 0;
    l.dyn_row.clear();
    for (int k = 0; k < N_; ++k) l.dyn_row.push_back(4 + 4 * k);
    return true;
  }
  /// The measured state held over the horizon.
  Eigen::VectorXd guess() const {
    Eigen::VectorXd w = Eigen::VectorXd::Zero(nw_);
    for (int k = 0; k <= N_; ++k) w.segment<4>(xi(k)) = x0;
    return w;
  }

 private:
  int N_, nw_ = 0, ng_ = 0;
  bool soft_;
};

NlpSolverSettings tightIpopt() {
  NlpSolverSettings s;
  s.tolerance = 1e-11;
  s.constraint_tolerance = 1e-11;
  s.max_iterations = 1000;
  s.max_cpu_time_s = 30.0;
  s.warm_start = false;
  return s;
}

double relDiff(double a, double b) {
  return std::abs(a - b) / (1.0 + std::abs(a));
}

TEST(SqpSolver, MatchesIpoptOnAPointMassOcpWithEveryKindOfRow) {
  for (const bool soft : {true, false}) {
    for (const int N : {1, 3, 12}) {
      PointMassOcp ocp(N, soft);
      if (!soft) ocp.eps = 4.5;  // a hard terminal set reachable within every horizon
      ocp.u_prev << 0.5, -0.5;
      IpoptSolver ipopt(tightIpopt());
      SqpSettings st;
      st.project_hessian = true;
      SqpSolver sqp(st);
      NlpPoint start;
      start.w = ocp.guess();
      const NlpSolveResult a = ipopt.solve(ocp, start);
      const NlpSolveResult b = sqp.solve(ocp, start);
      ASSERT_TRUE(a.ok()) << toString(a.status);
      ASSERT_EQ(b.status, SolveStatus::kSolved) << "N " << N << " soft " << soft;
      EXPECT_LT(b.constraint_violation, 1e-8);
      // both report the KKT stationarity of their multipliers
      EXPECT_LT(b.stationarity, 1e-6 * (1.0 + b.point.lambda_g.cwiseAbs().maxCoeff()));
      EXPECT_LT(a.stationarity, 1e-6 * (1.0 + a.point.lambda_g.cwiseAbs().maxCoeff()));
      EXPECT_LT(relDiff(a.objective, b.objective), 1e-6) << a.objective << " " << b.objective;
      // Ipopt relaxes every bound by 1e-8 (bound_relax_factor) and the N = 12 instance is
      // weakly degenerate at the rate limits: its primal point moves 4e-6 for that 1e-8; the
      // paper's problems below are compared to 1e-6
      EXPECT_LT((a.point.w - b.point.w).cwiseAbs().maxCoeff(), N == 12 ? 1e-5 : 1e-6) << "N " << N;
      // the multipliers of the NLP as well (Ipopt's sign convention)
      EXPECT_LT((a.point.lambda_g - b.point.lambda_g).cwiseAbs().maxCoeff(),
                1e-4 * (1.0 + a.point.lambda_g.cwiseAbs().maxCoeff()));
    }
  }
}

TEST(SqpSolver, ObstacleConstraintIsActiveAndHeld) {
  PointMassOcp ocp(12);
  ocp.obs << 1.0, 0.3;  // on the straight path to the goal
  ocp.r_obs = 0.35;
  SqpSettings st;
  st.project_hessian = true;
  SqpSolver sqp(st);
  NlpPoint start;
  start.w = ocp.guess();
  const NlpSolveResult b = sqp.solve(ocp, start);
  ASSERT_EQ(b.status, SolveStatus::kSolved);
  double closest = 1e9;
  for (int k = 1; k <= 12; ++k)
    closest = std::min(closest, (b.point.w.segment<2>(ocp.xi(k)) - ocp.obs).norm());
  EXPECT_GE(closest, ocp.r_obs - 1e-8);
  EXPECT_LT(closest, ocp.r_obs + 1e-6);  // active: the path grazes the obstacle
}

// A well-conditioned instance: the obstacle and the terminal set inactive.
PointMassOcp wellConditionedOcp() {
  PointMassOcp ocp(8, false);
  ocp.eps = 100.0;
  ocp.obs << 10.0, 10.0;
  return ocp;
}

SqpSettings realTimeSettings() {
  SqpSettings rti;
  rti.mode = SqpMode::kRealTime;
  rti.project_hessian = true;
  return rti;
}

TEST(SqpSolver, RealTimeIterationIsPreparationThenFeedbackAndRepeatedItConverges) {
  // the real-time iteration is a Newton-type method, and at a fixed state its iterates converge
  // to the SQP solution
  PointMassOcp ocp = wellConditionedOcp();
  const SqpSettings rti = realTimeSettings();
  SqpSettings converge;
  converge.project_hessian = true;
  SqpSolver a(rti), b(rti), full(converge);
  NlpPoint start;
  start.w = ocp.guess();
  // the first real-time solve starts the scheme from a converged SQP solution
  const NlpSolveResult init = a.solve(ocp, start);
  ASSERT_TRUE(init.ok());
  EXPECT_GT(init.iterations, 1);
  EXPECT_LT(init.constraint_violation, 1e-8);
  // then one iteration per call: from the previous solution, for a new measured state
  start = init.point;
  ocp.x0 << 0.02, -0.01, 0.05, 0.0;
  const NlpSolveResult one = a.solve(ocp, start);
  b.prepare(ocp, start);
  const NlpSolveResult split = b.feedback(ocp, ocp.x0);
  EXPECT_EQ(one.iterations, 1);
  EXPECT_EQ(one.status, SolveStatus::kSolved);
  EXPECT_GT(one.preparation_time_s, 0.0);
  EXPECT_GT(one.feedback_time_s, 0.0);
  EXPECT_EQ((one.point.w - split.point.w).cwiseAbs().maxCoeff(), 0.0);
  // the feedback takes the measured state it is given: x_0 of the result is that state
  Eigen::Vector4d other(0.05, -0.02, 0.1, 0.0);
  b.prepare(ocp, start);
  const NlpSolveResult moved = b.feedback(ocp, other);
  EXPECT_LT((moved.point.w.head<4>() - other).cwiseAbs().maxCoeff(), 1e-12);
  // iterating RTI from its own result at a fixed state converges to the SQP solution
  const NlpSolveResult ref = full.solve(ocp, start);
  ASSERT_EQ(ref.status, SolveStatus::kSolved);
  NlpPoint p = one.point;
  for (int i = 0; i < 30; ++i) p = a.solve(ocp, p).point;
  // to the accuracy of the real-time QPs (relative residuals 1e-8: qp_real_time) ...
  EXPECT_LT((p.w - ref.point.w).cwiseAbs().maxCoeff(), 2e-6);
  EXPECT_GT((p.w - ref.point.w).cwiseAbs().maxCoeff(), 1e-10);  // they are in effect
  // ... and to the full SQP's with the full SQP's QP tolerances
  SqpSettings tight = rti;
  tight.qp_real_time = tight.qp;
  SqpSolver c(tight);
  ASSERT_TRUE(c.solve(ocp, init.point).ok());  // the converged start of the scheme
  p = one.point;
  for (int i = 0; i < 30; ++i) p = c.solve(ocp, p).point;
  EXPECT_LT((p.w - ref.point.w).cwiseAbs().maxCoeff(), 1e-7);
}

// A model that returns NaN (here: an obstacle row at a NaN centre; in the closed loop a robot
// driven far out of its workspace) is a failed solve, SolveStatus::kError, which the
// controllers fall back on; it used to escape as the QP's std::invalid_argument ("ocp qp: NaN
// bound") and end the whole run. Full SQP, the real-time path and prepare/feedback alike; and
// the solver works again once the model is finite.
TEST(SqpSolver, NonFiniteModelValuesAreASolveErrorNotAnException) {
  PointMassOcp ocp = wellConditionedOcp();
  SqpSettings full_settings;
  full_settings.project_hessian = true;
  SqpSolver full(full_settings), rti(realTimeSettings());
  NlpPoint start;
  start.w = ocp.guess();
  const NlpSolveResult init = rti.solve(ocp, start);
  ASSERT_TRUE(init.ok());
  ocp.obs(0) = std::numeric_limits<double>::quiet_NaN();
  for (SqpSolver* s : {&full, &rti}) {
    NlpSolveResult r;
    EXPECT_NO_THROW(r = s->solve(ocp, init.point));
    EXPECT_EQ(r.status, SolveStatus::kError);
    EXPECT_FALSE(r.ok());
    EXPECT_EQ(r.point.w.size(), init.point.w.size());
  }
  NlpSolveResult fb;
  rti.prepare(ocp, init.point);
  EXPECT_NO_THROW(fb = rti.feedback(ocp, ocp.x0));
  EXPECT_EQ(fb.status, SolveStatus::kError);
  EXPECT_EQ(fb.qp_iterations, 0);
  ocp.obs << 10.0, 10.0;
  EXPECT_TRUE(rti.solve(ocp, init.point).ok());
  EXPECT_TRUE(full.solve(ocp, init.point).ok());
}

// A real-time iterate that violates the constraints by more than rti_violation_tolerance (here:
// the quadratic drag's dynamics defects after a jump of the measured velocity) is not reported
// as usable: without the rescue the call says so; with it the same call iterates on until the
// iterate is usable (by default) or converged (rti_rescue_converge), and the next call is a
// real-time iteration again.
TEST(SqpSolver, RealTimeRescueIteratesUntilTheIterateIsUsable) {
  PointMassOcp ocp = wellConditionedOcp();
  ocp.provide_transition = false;  // the rescue alone (the rollout: the next test)
  const SqpSettings rti = realTimeSettings();
  SqpSettings bare = rti, converge = rti;
  bare.rti_rescue = false;
  converge.rti_rescue_converge = true;
  SqpSolver usable(rti), none(bare), full(converge);
  NlpPoint start;
  start.w = ocp.guess();
  for (SqpSolver* s : {&usable, &none, &full}) ASSERT_TRUE(s->solve(ocp, start).ok());
  start = usable.solve(ocp, start).point;  // converged, then one real-time iteration
  ocp.x0 << 0.0, 0.0, 1.4, -1.4;           // the measured velocity jumps
  const NlpSolveResult a = none.solve(ocp, start);
  const NlpSolveResult b = usable.solve(ocp, start);
  const NlpSolveResult c = full.solve(ocp, start);
  EXPECT_EQ(a.iterations, 1);
  EXPECT_GT(a.constraint_violation, rti.rti_violation_tolerance);
  EXPECT_GT(b.iterations, 1);
  EXPECT_TRUE(b.ok());
  EXPECT_LE(b.constraint_violation, rti.rti_violation_tolerance);
  EXPECT_EQ(b.violation_tolerance, rti.rti_violation_tolerance);
  EXPECT_GT(b.constraint_violation, 1e-6);  // usable, not converged
  EXPECT_TRUE(c.ok());
  EXPECT_LE(c.constraint_violation, 1e-6);
  EXPECT_GT(c.iterations, b.iterations);
  // the rescued iterate starts the real-time iterations again
  const NlpSolveResult next = usable.solve(ocp, b.point);
  EXPECT_EQ(next.iterations, 1);
  RecordProperty("violation_rti", std::to_string(a.constraint_violation));
  RecordProperty("iterations_usable", std::to_string(b.iterations));
  RecordProperty("iterations_converged", std::to_string(c.iterations));
}

// A real-time iterate is judged on its hard rows and bounds: softened ones (Nlp::softPenalties)
// that stay violated in every solution (the measured speed 1.2 above a soft bound 0.6 that x_1
// cannot reach) do not make it unusable. Judged with them, every real-time sample ran a rescue
// to the iteration limit.
TEST(SqpSolver, RealTimeIterateWithViolatedSoftRowsIsUsableWithoutARescue) {
  PointMassOcp ocp(8, false);
  ocp.x0 << 0.0, 0.0, 1.2, 0.0;
  ocp.v_max = 0.6;
  ocp.eps = 100.0;
  ocp.obs << 10.0, 10.0;
  ocp.soft_g = Eigen::VectorXd::Zero(ocp.numConstraints());
  ocp.soft_w = Eigen::VectorXd::Zero(ocp.numVariables());
  for (int k = 1; k <= 8; ++k) ocp.soft_w.segment(ocp.xi(k) + 2, 2).setConstant(20.0);
  SqpSolver rti(realTimeSettings());
  NlpPoint start;
  start.w = ocp.guess();
  const NlpSolveResult first = rti.solve(ocp, start);  // converges fully
  ASSERT_EQ(first.status, SolveStatus::kSolved);
  ASSERT_GT(first.soft_violation, 0.05);
  const NlpSolveResult next = rti.solve(ocp, first.point);
  EXPECT_TRUE(next.ok());
  EXPECT_EQ(next.iterations, 1);  // one real-time iteration, no rescue
  EXPECT_GT(next.soft_violation, 0.05);
  EXPECT_LE(next.hard_violation, next.violation_tolerance);
  EXPECT_EQ(next.violation_tolerance, realTimeSettings().rti_violation_tolerance);
}

// The repair before a rescue: an iterate that is not usable because of dynamics defects gets its
// states simulated again from the QP's inputs, from the first stage whose defect is above the
// tolerance; its inputs stay those of the real-time iteration and every row is evaluated again.
TEST(SqpSolver, RealTimeRolloutKeepsTheInputsAndSimulatesTheStates) {
  PointMassOcp ocp = wellConditionedOcp();
  const SqpSettings rti = realTimeSettings();
  SqpSettings bare = rti, roll = rti;
  bare.rti_rescue = false;
  bare.rti_rollout = false;
  roll.rti_rescue = false;
  SqpSolver rolled(roll), none(bare), both(rti);
  NlpPoint start;
  start.w = ocp.guess();
  NlpPoint converged;
  for (SqpSolver* s : {&rolled, &none, &both}) {
    const NlpSolveResult c = s->solve(ocp, start);
    ASSERT_TRUE(c.ok());
    converged = c.point;
  }
  ocp.x0 << 0.0, 0.0, 1.4, -1.4;  // the measured velocity jumps
  const NlpSolveResult a = none.solve(ocp, converged);
  ASSERT_GT(a.constraint_violation, rti.rti_violation_tolerance);
  EXPECT_EQ(a.rollout_stages, 0);
  Eigen::VectorXd ga, gb, wl, wh, gl, gh;
  ocp.constraints(a.point.w, ga);
  ocp.bounds(wl, wh, gl, gh);
  const int N = 8;
  int first = -1;
  for (int k = 0; k < N && first < 0; ++k)
    if (ga.segment<4>(4 + 4 * k).cwiseAbs().maxCoeff() > rti.rti_violation_tolerance) first = k;
  ASSERT_GE(first, 0) << "the jump leaves dynamics defects";
  const NlpSolveResult b = rolled.solve(ocp, converged);
  EXPECT_EQ(b.iterations, 1);
  EXPECT_EQ(b.rollout_stages, N - first);
  ocp.constraints(b.point.w, gb);
  for (int k = 0; k < N; ++k) {
    // the inputs, and the states up to the first defective stage, are the real-time iterate's
    EXPECT_EQ(b.point.w.segment<2>(ocp.ui(k)), a.point.w.segment<2>(ocp.ui(k))) << k;
    if (k <= first) {
      EXPECT_EQ(b.point.w.segment<4>(ocp.xi(k)), a.point.w.segment<4>(ocp.xi(k))) << k;
    }
    // from there on the states are a trajectory of the model
    if (k >= first) {
      EXPECT_LE(gb.segment<4>(4 + 4 * k).cwiseAbs().maxCoeff(), 1e-15) << k;
    }
  }
  // the reported violation is that of the new point: every row and bound evaluated again
  double viol = 0.0;
  for (int r = 0; r < gb.size(); ++r) viol = std::max({viol, gl(r) - gb(r), gb(r) - gh(r)});
  for (int v = 0; v < wl.size(); ++v)
    viol = std::max({viol, wl(v) - b.point.w(v), b.point.w(v) - wh(v)});
  EXPECT_EQ(b.constraint_violation, viol);
  EXPECT_LT(b.constraint_violation, a.constraint_violation);
  // with the rescue as well: usable after the rollout, or rescued from it
  const NlpSolveResult c = both.solve(ocp, converged);
  EXPECT_TRUE(c.ok());
  EXPECT_LE(c.constraint_violation, rti.rti_violation_tolerance);
  EXPECT_EQ(c.rollout_stages, N - first);
  EXPECT_EQ(c.iterations == 1, b.constraint_violation <= rti.rti_violation_tolerance);
  // an Nlp without stageTransition: no rollout, the rescue as before
  ocp.provide_transition = false;
  const NlpSolveResult d = rolled.solve(ocp, converged);
  EXPECT_EQ(d.rollout_stages, 0);
  RecordProperty("violation_rti", std::to_string(a.constraint_violation));
  RecordProperty("violation_after_rollout", std::to_string(b.constraint_violation));
  RecordProperty("first_rolled_stage", std::to_string(first));
}

TEST(SqpSolver, SoftRowsMakeAnInfeasibleLinearizationSolvable) {
  PointMassOcp ocp(4, false);
  ocp.eps = 0.01;  // the goal 2 m away cannot be reached in 0.8 s at |a| <= 2
  SqpSettings hs;
  hs.project_hessian = true;
  SqpSolver hard(hs);
  NlpPoint start;
  start.w = ocp.guess();
  const NlpSolveResult h = hard.solve(ocp, start);
  EXPECT_FALSE(h.ok() && h.constraint_violation <= 1e-6) << toString(h.status);
  SqpSettings st;
  st.project_hessian = true;
  st.soft_penalty = 100.0;
  SqpSolver soft(st);
  const NlpSolveResult s = soft.solve(ocp, start);
  EXPECT_EQ(s.status, SolveStatus::kSolved);
  EXPECT_GT(s.constraint_violation, 0.1);  // the terminal row is violated, and reported
}

// Soft rows and bounds declared by the Nlp (Nlp::softPenalties), from a state outside its set:
// the measured speed 1.2 above the bound 0.6 that x_1 cannot reach, a terminal set out of reach.
// Hard: infeasible. Soft (the speed bounds of x_1..N, the obstacle rows, the rate rows of k >= 1
// and the terminal row, each with its own penalty): the SQP on its QPs with soft rows and
// bounds and Ipopt on the elastic NLP (ElasticNlp) agree on the exact-penalty solution.
TEST(SqpSolver, MatchesIpoptOnSoftRowsAndBoundsDeclaredByTheNlp) {
  for (const int N : {3, 8}) {
    PointMassOcp ocp(N, false);
    ocp.x0 << 0.0, 0.0, 1.2, 0.0;
    ocp.v_max = 0.6;
    ocp.eps = 0.01;
    SqpSettings st;
    st.project_hessian = true;
    NlpPoint start;
    start.w = ocp.guess();
    {
      SqpSolver hard(st);
      const NlpSolveResult h = hard.solve(ocp, start);
      EXPECT_FALSE(h.ok() && h.constraint_violation <= 1e-6) << toString(h.status);
      EXPECT_EQ(h.soft_violation, 0.0);
      EXPECT_EQ(h.hard_violation, h.constraint_violation);
    }
    ocp.soft_g = Eigen::VectorXd::Zero(ocp.numConstraints());
    ocp.soft_w = Eigen::VectorXd::Zero(ocp.numVariables());
    for (int k = 1; k <= N; ++k) {
      ocp.soft_g(ocp.obstacleRow(k)) = 30.0;
      ocp.soft_w.segment(ocp.xi(k) + 2, 2).setConstant(20.0 + k);
      if (k < N) ocp.soft_g.segment(ocp.rateRow(k), 2).setConstant(40.0);
    }
    ocp.soft_g(ocp.numConstraints() - 1) = 5.0;  // the terminal row
    SqpSolver sqp(st);
    IpoptSolver ipopt(tightIpopt());
    const NlpSolveResult a = ipopt.solve(ocp, start);
    const NlpSolveResult b = sqp.solve(ocp, start);
    ASSERT_TRUE(a.ok()) << toString(a.status);
    ASSERT_EQ(b.status, SolveStatus::kSolved) << "N " << N;
    EXPECT_LT(b.hard_violation, 1e-8);
    EXPECT_LT(a.hard_violation, 1e-7);
    EXPECT_GT(b.soft_violation, 0.05);  // the speed of x_1 and the terminal row stay violated
    EXPECT_EQ(b.constraint_violation, std::max(b.hard_violation, b.soft_violation));
    EXPECT_LT(b.inequality_violation, 1e-8);  // the softened bounds and rows left out
    EXPECT_NEAR(a.soft_violation, b.soft_violation, 1e-6);
    EXPECT_LT(relDiff(a.objective, b.objective), 1e-6) << a.objective << " " << b.objective;
    EXPECT_LT((a.point.w - b.point.w).cwiseAbs().maxCoeff(), 1e-6) << "N " << N;
    // the stage-0 rate rows stay hard: u_0 within du h of u_prev, so x_1 keeps its excess speed
    EXPECT_LE((b.point.w.segment(ocp.ui(0), 2) - ocp.u_prev).cwiseAbs().maxCoeff(),
              ocp.du * ocp.h + 1e-8);
    EXPECT_GT(b.point.w(ocp.xi(1) + 2), ocp.v_max + 0.05);
  }
}

// Ipopt warm-started on the elastic NLP from its own solution (the receding horizon's next
// solve from the shifted plan is a nearby point): ElasticNlp::lift gives the elastic variables'
// bound duals from their stationarity (rho -/+ lambda), so the warm solve starts at the KKT
// point and ends within a few iterations. With those duals at 0 (Ipopt then pushes them to
// 1e-6) every leader solve of a generated scenario ran into the iteration limit.
TEST(IpoptSolver, WarmStartOnSoftRowsBeginsAtTheElasticKktPoint) {
  PointMassOcp ocp(8, false);
  ocp.x0 << 0.0, 0.0, 1.2, 0.0;
  ocp.v_max = 0.6;
  ocp.eps = 0.01;
  ocp.soft_g = Eigen::VectorXd::Zero(ocp.numConstraints());
  ocp.soft_w = Eigen::VectorXd::Zero(ocp.numVariables());
  for (int k = 1; k <= 8; ++k) {
    ocp.soft_g(ocp.obstacleRow(k)) = 300.0;
    ocp.soft_w.segment(ocp.xi(k) + 2, 2).setConstant(200.0);
  }
  ocp.soft_g(ocp.numConstraints() - 1) = 50.0;  // the terminal row
  NlpSolverSettings st;
  st.max_iterations = 200;
  st.warm_start = true;
  IpoptSolver ipopt(st);
  NlpPoint start;
  start.w = ocp.guess();
  const NlpSolveResult cold = ipopt.solve(ocp, start);
  ASSERT_EQ(cold.status, SolveStatus::kSolved);
  ASSERT_EQ(cold.point.lambda_g.size(), ocp.numConstraints());
  EXPECT_GT(cold.soft_violation, 0.05);  // soft rows active and violated: both dual cases
  const NlpSolveResult warm = ipopt.solve(ocp, cold.point);
  ASSERT_EQ(warm.status, SolveStatus::kSolved);
  EXPECT_LE(warm.iterations, 6) << "cold " << cold.iterations;
  EXPECT_LT((warm.point.w - cold.point.w).cwiseAbs().maxCoeff(), 1e-5);
}

// A QP that ends in a numerical error is solved once more with SqpSettings::qp_retry. Here
// every QP of the first attempt is made to fail: tolerances of 0 cannot be met, so the interior
// point runs to the end of its central path, where the factorization overflows. With the retry
// the SQP converges to the solution of the default settings and counts the retries; without it,
// it reports the error.
TEST(SqpSolver, RetriesAQpThatEndsInANumericalErrorWithItsRetrySettings) {
  PointMassOcp ocp(8);
  NlpPoint start;
  start.w = ocp.guess();
  SqpSettings reference;
  reference.project_hessian = true;
  SqpSolver ref(reference);
  const NlpSolveResult r = ref.solve(ocp, start);
  ASSERT_EQ(r.status, SolveStatus::kSolved);
  EXPECT_EQ(r.qp_retries, 0);
  SqpSettings failing = reference;
  failing.qp.tol_stationarity = failing.qp.tol_complementarity = 0.0;
  failing.qp.tol_equality = failing.qp.tol_inequality = 0.0;
  failing.qp.max_iterations = 10000;
  SqpSolver retried(failing);
  const NlpSolveResult a = retried.solve(ocp, start);
  ASSERT_EQ(a.status, SolveStatus::kSolved);
  // most first attempts fail (26 of 28 iterations here), every retry solves
  EXPECT_GT(a.qp_retries, a.iterations / 2);
  EXPECT_LE(a.qp_retries, a.iterations);
  EXPECT_LT((a.point.w - r.point.w).cwiseAbs().maxCoeff(), 1e-5);
  failing.retry_failed_qp = false;
  SqpSolver plain(failing);
  const NlpSolveResult b = plain.solve(ocp, start);
  EXPECT_EQ(b.status, SolveStatus::kError);
  EXPECT_EQ(b.qp_retries, 0);
}

class CrossStageRow final : public Nlp {
 public:
  int numVariables() const override { return 5; }  // x0, u0, x1, u1, x2
  int numConstraints() const override { return 4; }
  void bounds(Eigen::VectorXd& wl, Eigen::VectorXd& wh, Eigen::VectorXd& gl,
              Eigen::VectorXd& gh) const override {
    wl.setConstant(5, -1e20), wh.setConstant(5, 1e20), gl.setZero(4), gh.setZero(4);
  }
  void jacobianStructure(std::vector<int>& r, std::vector<int>& c) const override {
    r = {0, 1, 1, 1, 2, 2, 2, 3, 3};
    c = {0, 0, 1, 2, 2, 3, 4, 0, 4};  // row 3 couples x_0 and x_2
  }
  double objective(const Eigen::VectorXd&) override { return 0.0; }
  void objectiveGradient(const Eigen::VectorXd& w, Eigen::VectorXd& g) override {
    g.setZero(w.size());
  }
  void constraints(const Eigen::VectorXd&, Eigen::VectorXd& g) override { g.setZero(4); }
  void jacobianValues(const Eigen::VectorXd&, Eigen::VectorXd& v) override { v.setOnes(9); }
  bool hessianStructure(std::vector<int>& r, std::vector<int>& c) const override {
    r = {0};
    c = {0};
    return true;
  }
  bool ocpLayout(OcpLayout& l) const override {
    l.N = 2;
    l.x_start = {0, 2, 4}, l.x_size = {1, 1, 1};
    l.u_start = {1, 3, 5}, l.u_size = {1, 1, 0};
    l.init_row = 0;
    l.dyn_row = {1, 2};
    return true;
  }
};

TEST(SqpSolver, RejectsRowsThatCoupleDistantStages) {
  CrossStageRow nlp;
  SqpSolver sqp;
  NlpPoint start;
  start.w = Eigen::VectorXd::Zero(5);
  EXPECT_THROW(sqp.solve(nlp, start), std::invalid_argument);
}

TEST(SqpSolver, SolvesWithoutHeapAllocationAfterTheFirstSolve) {
  for (const SqpMode mode : {SqpMode::kFull, SqpMode::kRealTime}) {
    PointMassOcp ocp(10);
    ocp.obs << 10.0, 10.0;  // the allocation count, not the nonconvexity, is tested here
    // and soft rows and bounds the Nlp declares (Nlp::softPenalties), read at every iteration
    ocp.soft_g = Eigen::VectorXd::Zero(ocp.numConstraints());
    ocp.soft_w = Eigen::VectorXd::Zero(ocp.numVariables());
    for (int k = 1; k <= 10; ++k) {
      ocp.soft_g(ocp.obstacleRow(k)) = 100.0;
      ocp.soft_w.segment(ocp.xi(k) + 2, 2).setConstant(100.0);
    }
    SqpSettings st;
    st.mode = mode;
    // Gauss-Newton (the controllers' setting): project_hessian uses Eigen's eigensolver, which
    // allocates inside compute()
    st.project_hessian = false;
    st.soft_penalty = 1e3;
    st.max_iterations = 200;  // Gauss-Newton converges linearly here: 56 iterations
    SqpSolver sqp(st);
    NlpPoint start;
    start.w = ocp.guess();
    NlpSolveResult out;
    sqp.solve(ocp, start, out);
    ASSERT_TRUE(out.ok()) << toString(out.status) << " after " << out.iterations;
    start.w = out.point.w;
    ocp.x0(2) = 0.1;  // a new measured state
    long n = 0;
    {
      test::CountAllocations count;
      sqp.solve(ocp, start, out);
      n = count.count();
    }
    EXPECT_TRUE(out.ok());
    EXPECT_EQ(n, 0) << "mode " << static_cast<int>(mode);
  }
}

// An NlpSolver that solves with Ipopt (tight tolerances; its result drives the closed loop) and
// with the SQP from the same start, and records how far apart they are.
class Comparing final : public NlpSolver {
  // Gauss-Newton SQP converges linearly: allow it the iterations to reach the tolerances
  static SqpSettings converging() {
    SqpSettings s;
    s.max_iterations = 300;
    return s;
  }

 public:
  Comparing(int every, std::vector<double>* dw, std::vector<double>* df, int* sqp_failures)
      : ref_(tightIpopt()),
        sqp_(converging()),
        every_(every),
        dw_(dw),
        df_(df),
        fail_(sqp_failures) {}
  std::string name() const override { return "ipopt+sqp"; }
  NlpSolveResult solve(Nlp& nlp, const NlpPoint& start) override {
    NlpSolveResult a = ref_.solve(nlp, start);
    if (calls_++ % every_ == 0 && a.ok()) {
      const NlpSolveResult b = sqp_.solve(nlp, start);
      if (b.status != SolveStatus::kSolved || b.constraint_violation > 1e-8) {
        ++*fail_;
        ADD_FAILURE() << "SQP " << toString(b.status) << " after " << b.iterations
                      << " iterations, violation " << b.constraint_violation << " (Ipopt "
                      << toString(a.status) << ", objective " << a.objective << " vs "
                      << b.objective << ")";
      }
      const double scale = 1.0 + a.point.w.cwiseAbs().maxCoeff();
      dw_->push_back((a.point.w - b.point.w).cwiseAbs().maxCoeff() / scale);
      df_->push_back(relDiff(a.objective, b.objective));
    }
    return a;
  }

 private:
  IpoptSolver ref_;
  SqpSolver sqp_;
  int every_, calls_ = 0;
  std::vector<double>* dw_;
  std::vector<double>* df_;
  int* fail_;
};

void expectSqpMatchesIpoptAlong(ControllerKind kind, double duration, int every) {
  Scenario sc = paperScenario();
  sc = sc.edited([&](ScenarioSpec& e) { e.duration = duration; });
  std::vector<std::vector<double>> dw(3), df(3);
  std::vector<int> fails(3, 0);
  ClosedLoopOptions o;
  o.make_solver = [&](int i) {
    const auto k = static_cast<std::size_t>(i);
    return std::make_unique<Comparing>(every, &dw[k], &df[k], &fails[k]);
  };
  const RunResult r = runClosedLoop(sc, kind, o);
  const int n_ctrl = kind == ControllerKind::kCentralized ? 1 : 3;
  for (int i = 0; i < n_ctrl; ++i) {
    const auto k = static_cast<std::size_t>(i);
    ASSERT_GE(dw[k].size(), 3u) << "controller " << i;
    EXPECT_EQ(fails[k], 0) << "controller " << i;
    for (std::size_t s = 0; s < dw[k].size(); ++s) {
      EXPECT_LT(dw[k][s], 1e-6) << "controller " << i << " compared solve " << s;
      EXPECT_LT(df[k][s], 1e-6) << "controller " << i << " compared solve " << s;
    }
  }
  EXPECT_FALSE(r.plant_failed) << r.plant_error;
}

// the leader and both followers at every 6th sampling instant of the first 9 s of the paper's
// closed loop (the start, the pass round the obstacle)
TEST(SqpSolver, MatchesIpoptOnTheLeaderAndFollowersAlongThePaperClosedLoop) {
  expectSqpMatchesIpoptAlong(ControllerKind::kDecentralized, 9.0, 6);
}

TEST(SqpSolver, MatchesIpoptOnTheCentralizedProblemAlongThePaperClosedLoop) {
  expectSqpMatchesIpoptAlong(ControllerKind::kCentralized, 3.0, 5);
}

}  // namespace
}  // namespace cotrans
