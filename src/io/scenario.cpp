#include "cotrans/io/scenario.hpp"

#include "cotrans/model/paper_example.hpp"

namespace cotrans {

Scenario paperScenario() {
  const PaperExample ex = makePaperExample();
  Scenario s;
  s.name = "paper";
  s.team = ex.team;
  s.agents = ex.agents;
  s.q0 = ex.q_start;
  s.x_des = ex.x_O_goal;
  s.obstacles = {ex.obstacle};
  const int m = 4;
  AgentOcpSettings o;
  o.horizon = 5;
  o.dt = s.dt;
  o.substeps = 1;
  o.Q = Eigen::VectorXd::Constant(2 * m, 0.5);  // Q = P = 0.5 I_8, R = 0.5 I_4 (paper)
  o.P = Eigen::VectorXd::Constant(2 * m, 0.5);
  o.R = Eigen::VectorXd::Constant(m, 0.5);
  o.u_max = Eigen::VectorXd::Constant(m, 8.5);  // |u_ij| <= 8.5 (paper)
  o.du_max = 40.0;                              // chosen: |du/dt| <= 40 per component
  o.det_eps = 0.01;                             // chosen: |det(J J^T)| >= 0.01
  o.speed_margin = 0.02;            // chosen: speeds within 98% of their bounds at the nodes
  o.clearance = 0.1;                // chosen: sigma >= 0.1 absorbs intersample and tracking errors
  o.terminal = TerminalMode::kOff;  // terminal cost only; kHard is the paper's terminal set
  o.epsilon_terminal = 0.01;
  o.terminal_penalty = 100.0;
  o.track_weight = Eigen::VectorXd::Constant(2 * m, 1e3);
  o.num_obstacles = static_cast<int>(s.obstacles.size());
  int others = 0;
  for (const Link& l : ex.team.robots[0].links) others += static_cast<int>(l.volumes.size());
  o.num_other_volumes = 2 * others;  // the two other agents, same robot type
  s.leader = o;
  s.leader.role = AgentRole::kLeader;
  s.leader.num_attached_volumes = 2 * others;  // followers' bodies carried with the object
  s.leader.follower_arm_speed_limits = {ex.team.robots[1].arm_speed_limit,
                                        ex.team.robots[2].arm_speed_limit};
  s.follower = o;
  s.follower.role = AgentRole::kFollower;
  s.solver.max_iterations = 200;
  s.solver.tolerance = 1e-6;
  s.solver.max_cpu_time_s = 2.0;
  s.solver.warm_start = false;
  return s;
}

}  // namespace cotrans
