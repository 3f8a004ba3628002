#include "cotrans/sim/plant.hpp"

#include <stdexcept>

#include "cotrans/model/robot_algorithms.hpp"

namespace cotrans {

Rk4TeamPlant::Rk4TeamPlant(const TeamModel& team)
    : team_(team), td_(team), x_(Eigen::VectorXd::Zero(team.nx())), tau_(team.nu()) {
  for (const RobotModel& r : team.robots) rdata_.emplace_back(r);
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
    tau_.segment(team_.inputOffset(i), n) = jointTorque(rd, u[ui]);
  }
  teamStepRK4(team_, td_, x_, tau_, dt);
}

}  // namespace cotrans
