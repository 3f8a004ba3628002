#include "cotrans/sim/plant.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "../team_fixtures.hpp"
#include "cotrans/model/robot_algorithms.hpp"
#include "cotrans/model/team.hpp"

namespace cotrans {
namespace {

// A team without gravity, moving: the object has a twist and the agents push it on. The paper's
// team (3 planar mobile manipulators, m = 4) or two aerial manipulators in 6-D (n = 9, m = 6).
struct Moving {
  TeamModel team;
  Eigen::VectorXd x0;
  std::vector<VecT<double>> u;
  explicit Moving(bool aerial = false) {
    std::vector<VecJ<double>> q;
    VecT<double> v_O;
    if (aerial) {
      const test::AerialTeam at = test::makeAerialTeam(false);
      team = at.team;
      q = at.q;
      v_O.resize(6);
      v_O << 0.1, -0.05, 0.04, 0.05, -0.03, 0.08;
      VecT<double> a(6), b(6);
      a << 0.6, 0.2, -0.1, 0.02, 0.01, -0.02;
      b << -0.3, 0.3, 0.2, -0.01, 0.02, 0.03;
      u = {a, b};
    } else {
      const test::PaperTeam ex = test::paperTeam(false);
      team = ex.team;
      q = ex.q_start;
      v_O = Eigen::Vector4d(0.1, -0.05, 0.02, 0.1);
      u = {VecT<double>(Eigen::Vector4d(1.0, 0.5, 0.2, 0.1)),
           VecT<double>(Eigen::Vector4d(0.5, -0.3, 0.1, -0.05)),
           VecT<double>(Eigen::Vector4d(-0.2, 0.4, 0.0, 0.05))};
    }
    TeamData d(team);
    x0 = teamState(team, q);
    teamSetObjectVelocity(team, d, x0, v_O);
  }
};

// The continuous-time plant written out independently of TeamInput::kTaskWrenches: the torques
// tau_i = J_i(q_i)^T u_i - c qd_i formed from each RK4 stage's own state, then the projection.
Eigen::VectorXd referenceStep(const TeamModel& team, const Eigen::VectorXd& x,
                              const std::vector<VecT<double>>& u, double c, double dt) {
  TeamData d(team);
  auto f = [&](const Eigen::VectorXd& y) {
    Eigen::VectorXd tau(team.nu()), yd;
    for (int i = 0; i < team.agents(); ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const int n = team.robots[ui].nq();
      RobotData rd(team.robots[ui]);
      const VecJ<double> q = y.segment(team.stateOffset(i), n);
      const VecJ<double> qd = y.segment(team.stateOffset(i) + n, n);
      computeAgentTerms(team.robots[ui], rd, q, qd);
      // eq. (tau and u) with the null-space controller of an over-actuated robot (the aerial
      // team: n = 9 > m = 6), then the viscous joint damping
      tau.segment(team.inputOffset(i), n) =
          rd.J.transpose() * u[ui] + nullSpaceTorque(team.robots[ui], rd, q, qd) - c * qd;
    }
    teamForwardDynamics(team, d, y, tau, yd);
    return yd;
  };
  const Eigen::VectorXd k1 = f(x);
  const Eigen::VectorXd k2 = f(x + 0.5 * dt * k1);
  const Eigen::VectorXd k3 = f(x + 0.5 * dt * k2);
  const Eigen::VectorXd k4 = f(x + dt * k3);
  Eigen::VectorXd y = x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  teamProject(team, d, y);
  return y;
}

TEST(Rk4TeamPlant, StepIsRk4OfTheContinuousTimePlantWithTorquesAtEveryStage) {
  for (const bool aerial : {false, true}) {
    const Moving mv(aerial);
    const double c = 0.4, dt = 0.01;
    Rk4TeamPlant plant(mv.team, c);
    plant.reset(mv.x0);
    plant.step(mv.u, dt);
    const Eigen::VectorXd ref = referenceStep(mv.team, mv.x0, mv.u, c, dt);
    EXPECT_LT((plant.state() - ref).cwiseAbs().maxCoeff(), 1e-12) << aerial;
    EXPECT_GT((plant.state() - mv.x0).cwiseAbs().maxCoeff(), 1e-4) << aerial;  // it moved
  }
}

// The step length changes only the truncation error: 10 ms steps agree with 0.25 ms ones over
// one second of a moving, pushed, damped team, and halving the step cuts the error by about 16.
TEST(Rk4TeamPlant, TenMillisecondStepsAgreeWithAFineReferenceAtFourthOrder) {
  auto sci = [](double v) {
    std::ostringstream os;
    os << std::scientific << std::setprecision(2) << v;
    return os.str();
  };
  for (const bool aerial : {false, true}) {
    const Moving mv(aerial);
    auto run = [&](double dt) {
      Rk4TeamPlant plant(mv.team, 0.4);
      plant.reset(mv.x0);
      const int steps = static_cast<int>(std::lround(1.0 / dt));
      for (int s = 0; s < steps; ++s) plant.step(mv.u, dt);
      return Eigen::VectorXd(plant.state());
    };
    const Eigen::VectorXd fine = run(2.5e-4);
    const double e10 = (run(0.01) - fine).cwiseAbs().maxCoeff();
    const double e5 = (run(0.005) - fine).cwiseAbs().maxCoeff();
    EXPECT_GT((fine - mv.x0).cwiseAbs().maxCoeff(), 0.05) << aerial;  // the team did move
    EXPECT_LT(e10, 1e-7) << aerial;      // measured 5.2e-10 (paper team), 1.8e-8 (aerial team)
    EXPECT_GT(e10 / e5, 8.0) << aerial;  // fourth order: about 16
    const std::string name = aerial ? "aerial" : "paper";
    RecordProperty(name + "_error_10ms", sci(e10));
    RecordProperty(name + "_error_5ms", sci(e5));
  }
}

TEST(Rk4TeamPlant, RejectsInputsOfTheWrongCountOrSize) {
  const Moving mv;
  Rk4TeamPlant plant(mv.team);
  plant.reset(mv.x0);
  std::vector<VecT<double>> two(mv.u.begin(), mv.u.begin() + 2);
  EXPECT_THROW(plant.step(two, 1e-3), std::invalid_argument);
  std::vector<VecT<double>> bad = mv.u;
  bad[1] = VecT<double>::Zero(3);
  EXPECT_THROW(plant.step(bad, 1e-3), std::invalid_argument);
  EXPECT_THROW(Rk4TeamPlant(mv.team, -1.0), std::invalid_argument);
}

}  // namespace
}  // namespace cotrans
