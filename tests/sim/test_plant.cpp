#include "cotrans/sim/plant.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "cotrans/model/paper_example.hpp"
#include "cotrans/model/robot_algorithms.hpp"
#include "cotrans/model/team.hpp"

namespace cotrans {
namespace {

// The paper's team without gravity, moving: the object has a twist and the agents push it on.
struct Moving {
  PaperExample ex = makePaperExample(false);
  Eigen::VectorXd x0;
  std::vector<VecT<double>> u;
  Moving() {
    TeamData d(ex.team);
    x0 = teamState(ex.team, ex.q_start);
    teamSetObjectVelocity(ex.team, d, x0, VecT<double>(Eigen::Vector4d(0.1, -0.05, 0.02, 0.1)));
    u = {VecT<double>(Eigen::Vector4d(1.0, 0.5, 0.2, 0.1)),
         VecT<double>(Eigen::Vector4d(0.5, -0.3, 0.1, -0.05)),
         VecT<double>(Eigen::Vector4d(-0.2, 0.4, 0.0, 0.05))};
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
      forwardKinematics(team.robots[ui], rd, y.segment(team.stateOffset(i), n));
      computeJacobian(team.robots[ui], rd);
      tau.segment(team.inputOffset(i), n) =
          rd.J.transpose() * u[ui] - c * y.segment(team.stateOffset(i) + n, n);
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
  const Moving mv;
  const double c = 0.4, dt = 0.01;
  Rk4TeamPlant plant(mv.ex.team, c);
  plant.reset(mv.x0);
  plant.step(mv.u, dt);
  const Eigen::VectorXd ref = referenceStep(mv.ex.team, mv.x0, mv.u, c, dt);
  EXPECT_LT((plant.state() - ref).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT((plant.state() - mv.x0).cwiseAbs().maxCoeff(), 1e-3);  // it moved
}

// The step length changes only the truncation error: 10 ms steps agree with 0.25 ms ones over
// one second of a moving, pushed, damped team, and halving the step cuts the error by about 16.
TEST(Rk4TeamPlant, TenMillisecondStepsAgreeWithAFineReferenceAtFourthOrder) {
  const Moving mv;
  auto run = [&](double dt) {
    Rk4TeamPlant plant(mv.ex.team, 0.4);
    plant.reset(mv.x0);
    const int steps = static_cast<int>(std::lround(1.0 / dt));
    for (int s = 0; s < steps; ++s) plant.step(mv.u, dt);
    return Eigen::VectorXd(plant.state());
  };
  const Eigen::VectorXd fine = run(2.5e-4);
  const double e10 = (run(0.01) - fine).cwiseAbs().maxCoeff();
  const double e5 = (run(0.005) - fine).cwiseAbs().maxCoeff();
  EXPECT_GT((fine - mv.x0).cwiseAbs().maxCoeff(), 0.05);  // the team did move
  EXPECT_LT(e10, 1e-8);                                   // measured 5e-10
  EXPECT_GT(e10 / e5, 8.0);                               // fourth order: about 16
  auto sci = [](double v) {
    std::ostringstream os;
    os << std::scientific << std::setprecision(2) << v;
    return os.str();
  };
  RecordProperty("error_10ms", sci(e10));
  RecordProperty("error_5ms", sci(e5));
}

TEST(Rk4TeamPlant, RejectsInputsOfTheWrongCountOrSize) {
  const Moving mv;
  Rk4TeamPlant plant(mv.ex.team);
  plant.reset(mv.x0);
  std::vector<VecT<double>> two(mv.u.begin(), mv.u.begin() + 2);
  EXPECT_THROW(plant.step(two, 1e-3), std::invalid_argument);
  std::vector<VecT<double>> bad = mv.u;
  bad[1] = VecT<double>::Zero(3);
  EXPECT_THROW(plant.step(bad, 1e-3), std::invalid_argument);
  EXPECT_THROW(Rk4TeamPlant(mv.ex.team, -1.0), std::invalid_argument);
}

}  // namespace
}  // namespace cotrans
