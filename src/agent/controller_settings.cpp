#include "cotrans/agent/controller_settings.hpp"

#include <cmath>

namespace cotrans {

void checkControllerSpec(const SpecChecker& ck, const ControllerSpec& c) {
  ck.range("controller.terminal_penalty", c.terminal_penalty, 0.0, kMaxWeight);
  if (c.substeps < 1 || c.substeps > kMaxSubsteps)
    ck.fail("controller.substeps", "integer in [1, " + std::to_string(kMaxSubsteps) +
                                       "] expected, got " + std::to_string(c.substeps));
  ck.range("controller.brake_gain", c.brake_gain, 0.0, 1e3, "1/s");
  ck.range("controller.recovery_penalty", c.recovery_penalty, 1e-6, 1e9);
  ck.range("controller.follower_input_penalty", c.follower_input_penalty, 1e-6, 1e9);
  ck.range("controller.track_tolerance", c.track_tolerance, 1e-9, kMaxPosition);
  if (!(c.terminal_penalty >= 0.0) || !std::isfinite(c.terminal_penalty))
    ck.fail("controller.terminal_penalty", "finite non-negative value expected");
  if (!(c.speed_margin >= 0.0 && c.speed_margin < 1.0))
    ck.fail("controller.speed_margin", "a value in [0, 1) expected");
  if (!(c.follower_input_margin >= 0.0 && c.follower_input_margin < 1.0))
    ck.fail("controller.follower_input_margin", "a value in [0, 1) expected");
  if (!(c.position_margin >= 0.0 && c.position_margin <= 0.5))
    ck.fail("controller.position_margin", "a value in [0, 0.5] (rad or m) expected");
  if (!(c.det_margin >= 0.0 && c.det_margin <= 10.0))
    ck.fail("controller.det_margin", "a value in [0, 10] expected");
  if (!(c.brake_gain >= 0.0) || !std::isfinite(c.brake_gain))
    ck.fail("controller.brake_gain", "finite non-negative value expected");
  if (!(c.disturbance_gain >= 0.0 && c.disturbance_gain <= 1.0))
    ck.fail("controller.disturbance_gain", "value in [0, 1] expected");
  if (!(c.track_tolerance > 0.0)) ck.fail("controller.track_tolerance", "positive value expected");
  if (c.bound_follower_input_rates && !c.bound_follower_inputs)
    ck.fail("controller.bound_follower_input_rates",
            "needs controller.bound_follower_inputs: true");
  if (c.soft_follower_inputs && !c.bound_follower_inputs)
    ck.fail("controller.soft_follower_inputs", "needs controller.bound_follower_inputs: true");
}

void checkControllerForTeam(const SpecChecker& ck, const TransportProblem& problem,
                            const ControllerSpec& c) {
  if (!c.exact_follower_kinematics) {
    if (c.bound_follower_singularity)
      ck.fail("controller.bound_follower_singularity",
              "needs controller.exact_follower_kinematics: true");
    if (c.bound_follower_inputs)
      ck.fail("controller.bound_follower_inputs",
              "needs controller.exact_follower_kinematics: true");
    if (c.bound_follower_input_rates)
      ck.fail("controller.bound_follower_input_rates",
              "needs controller.exact_follower_kinematics: true");
    return;
  }
  const int m = problem.team().m();
  const std::vector<CoupledAgentModel>& agents = problem.agents();
  for (std::size_t i = 0; i < agents.size() && agents.size() > 1; ++i)
    if (agents[i].nq() != m)
      ck.fail("controller.exact_follower_kinematics",
              "the exact follower rows need n_i = m for every agent, and agents[" +
                  std::to_string(i) + "] ('" + agents[i].robot.name + "') has " +
                  std::to_string(agents[i].nq()) + " joints for a task of " + std::to_string(m) +
                  " coordinates (docs/controllers.md, \"Exact follower rows\")");
}

void addCarriedRobot(AgentOcpSettings& o, const RobotModel& rl, const ControllerSpec& c) {
  if (c.carry_follower_volumes) o.num_attached_volumes += countVolumes(rl);
  if (c.bound_follower_joints) {
    Eigen::VectorXd lo(rl.nq()), hi(rl.nq());
    for (int j = 0; j < rl.nq(); ++j) {
      lo(j) = rl.joints[static_cast<std::size_t>(j)].lower;
      hi(j) = rl.joints[static_cast<std::size_t>(j)].upper;
    }
    o.follower_q_lower.push_back(lo);
    o.follower_q_upper.push_back(hi);
  }
  if (c.bound_follower_arm_speeds) o.follower_arm_speed_limits.push_back(rl.arm_speed_limit);
}

std::vector<AgentOcpSettings> deriveAgentSettings(const TransportProblem& problem,
                                                  const ControllerSpec& c) {
  const ProblemSpec& spec = problem.spec();
  const int N = problem.numAgents();
  std::vector<AgentOcpSettings> out;
  // per-agent OCP settings with the counts derived from the team
  int total_volumes = 0;
  for (const RobotModel& r : problem.team().robots) total_volumes += countVolumes(r);
  for (int i = 0; i < N; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const AgentSpec& a = spec.agents[ui];
    AgentOcpSettings o;
    o.role = i == 0 ? AgentRole::kLeader : AgentRole::kFollower;
    o.horizon = spec.horizon;
    o.dt = spec.dt;
    o.substeps = c.substeps;
    o.Q = spec.Q;
    o.R = spec.R;
    o.P = spec.P;
    o.terminal = c.terminal;
    o.epsilon_terminal = spec.epsilon_terminal;
    o.terminal_penalty = c.terminal_penalty;
    o.u_max = a.u_max;
    o.du_max = a.du_max;
    o.det_eps = spec.det_eps;
    o.clearance = spec.clearance;
    o.speed_margin = c.speed_margin;
    o.position_margin = c.position_margin;
    o.det_margin = c.det_margin;
    o.brake_gain = c.brake_gain;
    o.recovery = c.recovery;
    o.recovery_penalty = c.recovery_penalty;
    o.follower_input_penalty = c.follower_input_penalty;
    o.soft_follower_inputs = c.soft_follower_inputs;  // used by whichever agent leads
    o.track_tolerance = c.track_tolerance;
    o.track_weight = spec.track_weight;
    o.gravity_compensated_cost = c.gravity_compensated_cost;
    o.lqr_terminal_weight = c.lqr_terminal_weight;
    o.num_obstacles = static_cast<int>(spec.obstacles.size());
    o.num_other_volumes = total_volumes - countVolumes(problem.team().robots[ui]);
    if (i == 0) {
      for (int l = 1; l < N; ++l)
        addCarriedRobot(o, problem.team().robots[static_cast<std::size_t>(l)], c);
      const bool any_follower_rows = c.bound_follower_joints || c.bound_follower_arm_speeds ||
                                     c.bound_follower_singularity || c.bound_follower_inputs;
      if (c.exact_follower_kinematics && any_follower_rows && N > 1)
        o.follower_models.assign(problem.agents().begin() + 1, problem.agents().end());
      o.bound_follower_singularity =
          c.bound_follower_singularity && c.exact_follower_kinematics && N > 1;
      if (c.bound_follower_inputs && c.exact_follower_kinematics) {
        bool rates = false;  // the wrench-rate rows when some follower's rate is bounded
        for (int l = 1; l < N; ++l) {
          const auto ul = static_cast<std::size_t>(l);
          o.follower_u_max.push_back(spec.agents[ul].u_max);
          o.follower_du_max.push_back(spec.agents[ul].du_max);
          rates = rates || std::isfinite(spec.agents[ul].du_max);
        }
        if (!rates || !c.bound_follower_input_rates) o.follower_du_max.clear();
      }
      o.follower_input_margin = c.follower_input_margin;
    }
    out.push_back(o);
  }
  return out;
}

}  // namespace cotrans
