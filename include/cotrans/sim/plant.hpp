// The plant a closed loop runs on: what the controllers act on and are measured from. It is kept
// apart from the controllers' models (style: plant separate from the controller's model), so a
// second, independent engine can take its place.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cotrans/common/types.hpp"
#include "cotrans/model/team.hpp"

namespace cotrans {

/// How far a plant with soft grasps (MuJoCo's weld equalities) is from rigid ones, at its current
/// state: the largest over agents of the distance between the object's pose and the pose agent i's
/// grasp prescribes (position in m, rotation angle in rad).
struct WeldViolation {
  double position_m = 0.0;
  double angle_rad = 0.0;
};

/// A simulated team. The state layout is the team's: x = [q_1; qd_1; ...; q_N; qd_N]
/// (TeamModel::stateOffset). Inputs are the agents' task-space wrenches u_i, held constant over
/// a step; each plant maps them to joint torques tau_i = J_i(q_i)^T u_i as its state evolves.
class Plant {
 public:
  virtual ~Plant() = default;
  /// A short name: "rk4" (our closed-chain model), "mujoco", ...
  virtual std::string name() const = 0;
  /// Puts the plant at rest-or-moving state x0 (the team layout).
  virtual void reset(const Eigen::VectorXd& x0) = 0;
  /// Advances the plant by dt with the wrenches u (one per agent). Throws std::runtime_error when
  /// the plant cannot go on (a singular configuration, a diverging integration).
  virtual void step(const std::vector<VecT<double>>& u, double dt) = 0;
  /// The plant's true state now, in the team layout; what constraints are checked on.
  virtual const Eigen::VectorXd& state() const = 0;
  /// The weld violation at the current state; none for a plant whose grasps are rigid.
  virtual std::optional<WeldViolation> weldViolation() const { return std::nullopt; }
  /// Switches agent i's robot to passive (a dead agent's, carried by the live ones after a leader
  /// failover: docs/controllers.md, "Leader failover") or back: a passive robot ignores its input
  /// and its drives apply its passive torque, its own gravity compensated (passiveTorque,
  /// model/team_dynamics.hpp). Throws std::invalid_argument for an agent not in the team.
  virtual void setPassive(int agent, bool passive) = 0;
};

/// Our own plant: the closed-chain team dynamics (model/team.hpp) integrated with one classical
/// RK4 step per call and projected back onto the grasp constraints. It keeps its own copy of the
/// team (which may differ from the controllers' models, model/mismatch.hpp). The wrenches are
/// held over the step; the torques tau_i = J_i(q_i)^T u_i - joint_damping qd_i follow the state
/// at every RK4 stage, so the step length sets only the truncation error.
class Rk4TeamPlant final : public Plant {
 public:
  explicit Rk4TeamPlant(TeamModel team, double joint_damping = 0.0);
  std::string name() const override { return "rk4"; }
  void reset(const Eigen::VectorXd& x0) override;
  void step(const std::vector<VecT<double>>& u, double dt) override;
  const Eigen::VectorXd& state() const override { return x_; }
  void setPassive(int agent, bool passive) override;

 private:
  TeamModel team_;
  double joint_damping_ = 0.0;
  TeamData td_;
  Eigen::VectorXd x_, u_;      ///< state; stacked wrenches [u_1; ...; u_N]
  std::vector<char> passive_;  ///< per agent: its robot applies its passive torque
};

}  // namespace cotrans
