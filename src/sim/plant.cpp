#include "cotrans/sim/plant.hpp"

#include <stdexcept>
#include <utility>

#include "cotrans/model/robot_algorithms.hpp"

namespace cotrans {

Rk4TeamPlant::Rk4TeamPlant(TeamModel team, double joint_damping)
    : team_(std::move(team)),
      joint_damping_(joint_damping),
      td_(team_),
      x_(Eigen::VectorXd::Zero(team_.nx())),
      tau_(team_.nu()) {
  if (!(joint_damping >= 0.0))
    throw std::invalid_argument("Rk4TeamPlant: joint_damping: non-negative value expected");
  for (const RobotModel& r : team_.robots) rdata_.emplace_back(r);
}

void Rk4TeamPlant::reset(const Eigen::VectorXd& x0) {
  if (x0.size() != x_.size())
    throw std::invalid_argument("Rk4TeamPlant::reset: state of size " + std::to_string(x0.size()) +
                                ", expected " + std::to_string(x_.size()));
  x_ = x0;
}

void Rk4TeamPlant::step(const std::vector<VecT<double>>& u, double dt) {
  const int N = team_.agents();
  if (static_cast<int>(u.size()) != N)
    throw std::invalid_argument("Rk4TeamPlant::step: " + std::to_string(u.size()) + " inputs for " +
                                std::to_string(N) + " agents");
  for (int i = 0; i < N; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const int n = team_.robots[ui].nq();
    RobotData& rd = rdata_[ui];
    forwardKinematics(team_.robots[ui], rd, x_.segment(team_.stateOffset(i), n));
    computeJacobian(team_.robots[ui], rd);
    tau_.segment(team_.inputOffset(i), n) =
        jointTorque(rd, u[ui]) - joint_damping_ * x_.segment(team_.stateOffset(i) + n, n);
  }
  teamStepRK4(team_, td_, x_, tau_, dt);
}

}  // namespace cotrans
