#include "cotrans/sim/plant.hpp"

#include <stdexcept>
#include <utility>

#include <string>

namespace cotrans {

Rk4TeamPlant::Rk4TeamPlant(TeamModel team, double joint_damping)
    : team_(std::move(team)),
      joint_damping_(joint_damping),
      td_(team_),
      x_(Eigen::VectorXd::Zero(team_.nx())),
      u_(team_.agents() * team_.m()),
      passive_(static_cast<std::size_t>(team_.agents()), 0) {
  if (!(joint_damping >= 0.0))
    throw std::invalid_argument("Rk4TeamPlant: joint_damping: non-negative value expected");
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
  const int m = team_.m();
  for (int i = 0; i < N; ++i) {
    const VecT<double>& ui = u[static_cast<std::size_t>(i)];
    if (ui.size() != m)
      throw std::invalid_argument("Rk4TeamPlant::step: input " + std::to_string(i + 1) +
                                  " of size " + std::to_string(ui.size()) + ", expected " +
                                  std::to_string(m));
    u_.segment(i * m, m) = ui;
  }
  // tau_i = J_i(q_i)^T u_i - c qd_i at every RK4 stage: the continuous-time plant
  teamStepRK4(team_, td_, x_, u_, TeamInput::kTaskWrenches, joint_damping_, dt, &passive_);
}

void Rk4TeamPlant::setPassive(int agent, bool passive) {
  if (agent < 0 || agent >= team_.agents())
    throw std::invalid_argument("Rk4TeamPlant::setPassive: agent " + std::to_string(agent + 1) +
                                " not in the team");
  passive_[static_cast<std::size_t>(agent)] = passive ? 1 : 0;
}

}  // namespace cotrans
