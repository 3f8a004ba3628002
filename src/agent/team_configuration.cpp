#include "cotrans/agent/team_configuration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

namespace cotrans {

namespace {

std::string str(int i) {
  return std::to_string(i);
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

}  // namespace

TeamConfiguration TeamConfiguration::initial(int agents) {
  TeamConfiguration c;
  for (int i = 0; i < agents; ++i) c.live.push_back(i);
  return c;
}

int TeamConfiguration::priorityOf(int i) const {
  const auto it = std::find(live.begin(), live.end(), i);
  return it == live.end() ? -1 : static_cast<int>(it - live.begin());
}

bool TeamConfiguration::isPassive(int i) const {
  return std::find(passive.begin(), passive.end(), i) != passive.end();
}

TeamConfiguration TeamConfiguration::without(int dead) const {
  if (!isLive(dead))
    throw std::invalid_argument("team configuration: agent " + str(dead + 1) + " is not live");
  TeamConfiguration c = *this;
  c.live.erase(c.live.begin() + priorityOf(dead));
  c.passive.push_back(dead);
  std::sort(c.passive.begin(), c.passive.end());
  ++c.epoch;
  return c;
}

TeamConfiguration TeamConfiguration::rejoined(int agent) const {
  if (!isPassive(agent))
    throw std::invalid_argument("team configuration: agent " + str(agent + 1) + " is not passive");
  TeamConfiguration c = *this;
  c.passive.erase(std::find(c.passive.begin(), c.passive.end(), agent));
  c.live.push_back(agent);
  ++c.epoch;
  return c;
}

void TeamConfiguration::validate(int agents) const {
  if (epoch < 0) throw std::invalid_argument("team configuration: negative epoch");
  if (live.empty()) throw std::invalid_argument("team configuration: no live agent");
  std::vector<int> seen(static_cast<std::size_t>(agents), 0);
  auto mark = [&](int i) {
    if (i < 0 || i >= agents || seen[static_cast<std::size_t>(i)]++ != 0)
      throw std::invalid_argument("team configuration: agent " + str(i + 1) + " out of 1.." +
                                  str(agents) + " or listed twice");
  };
  for (const int i : live) mark(i);
  for (const int i : passive) mark(i);
  if (static_cast<int>(live.size() + passive.size()) != agents)
    throw std::invalid_argument("team configuration: every agent must be live or passive");
  if (!std::is_sorted(passive.begin(), passive.end()))
    throw std::invalid_argument("team configuration: passive robots not in ascending order");
}

std::string TeamConfiguration::describe() const {
  std::string s = "epoch ";
  s += str(epoch);
  s += ": ";
  for (std::size_t k = 0; k < live.size(); ++k) {
    if (k > 0) s += '>';
    s += str(live[k] + 1);
  }
  if (!passive.empty()) {
    s += ", passive";
    for (const int p : passive) {
      s += ' ';
      s += str(p + 1);
    }
  }
  return s;
}

ConfiguredAgent configureAgent(const TeamTask& task, const TeamConfiguration& cfg, int i) {
  const int priority = cfg.priorityOf(i);
  if (priority < 0)
    throw std::invalid_argument("configureAgent: agent " + str(i + 1) + " is not live (" +
                                cfg.describe() + ")");
  const TeamModel& team = task.team();
  const ControllerSpec& ctl = task.controller();
  ConfiguredAgent a;
  a.role = priority == 0 ? AgentRole::kLeader : AgentRole::kFollower;
  a.settings = task.settingsOf(i);
  AgentOcpSettings& o = a.settings;
  o.role = a.role;
  o.num_attached_volumes = 0;
  o.follower_q_lower.clear();
  o.follower_q_upper.clear();
  o.follower_arm_speed_limits.clear();
  const bool exact =
      !task.settingsOf(0).follower_models.empty();  // the exact follower rows (opt-in)
  o.follower_models.clear();
  o.follower_u_max.clear();
  o.bound_follower_singularity = false;
  double sum = 0.0;
  for (const int l : cfg.live) sum += task.agents()[static_cast<std::size_t>(l)].c;
  a.c = task.agents()[static_cast<std::size_t>(i)].c / sum;
  // the prefetched stages would keep the load of their prefetch (AgentOcp::setLoad)
  if (!cfg.passive.empty()) o.prefetch = false;
  if (a.role != AgentRole::kLeader) return a;
  a.carried.assign(cfg.live.begin() + 1, cfg.live.end());
  a.carried.insert(a.carried.end(), cfg.passive.begin(), cfg.passive.end());
  for (const int l : a.carried) {
    const RobotModel& rl = team.robots[static_cast<std::size_t>(l)];
    addCarriedRobot(o, rl, ctl);
    if (exact) {
      // the exact rows of every carried robot, a live follower with its renormalized share
      CoupledAgentModel ml = task.agents()[static_cast<std::size_t>(l)];
      ml.c /= sum;
      o.follower_models.push_back(ml);
    }
  }
  if (exact) {
    o.bound_follower_singularity = ctl.bound_follower_singularity;
    // the input rows only without passive robots: a passive robot has no input to bound, and
    // the live followers' dynamics then carry the passive load, which these rows leave out
    if (ctl.bound_follower_inputs && cfg.passive.empty()) {
      bool rates = false;  // the wrench-rate rows when some follower's rate is bounded
      for (const int l : a.carried) {
        o.follower_u_max.push_back(task.settingsOf(l).u_max);
        o.follower_du_max.push_back(task.settingsOf(l).du_max);
        rates = rates || std::isfinite(task.settingsOf(l).du_max);
      }
      if (!rates || !ctl.bound_follower_input_rates) o.follower_du_max.clear();
    }
  }
  return a;
}

bool canCarry(const TeamTask& task, const TeamConfiguration& cfg, const Eigen::VectorXd& x,
              double margin, std::string* reason) {
  const TeamModel& team = task.team();
  for (const int i : cfg.live) {
    const auto ui = static_cast<std::size_t>(i);
    CoupledAgentModel a = task.agents()[ui];
    a.c = configureAgent(task, cfg, i).c;
    CoupledAgentData d(a);
    const int n = a.nq();
    computeCoupledTerms(a, d, VecJ<double>(x.segment(team.stateOffset(i), n)),
                        VecJ<double>::Zero(n));
    const VecT<double> u_g = gravityCompensatingInput(d);
    const Eigen::VectorXd& u_max = task.settingsOf(i).u_max;
    for (Eigen::Index c = 0; c < u_g.size() && c < u_max.size(); ++c)
      if (!(std::abs(u_g(c)) <= (1.0 - margin) * u_max(c))) {
        if (reason != nullptr)
          *reason = "agent " + str(i + 1) + " would need |u_" + str(static_cast<int>(c) + 1) +
                    "| = " + num(std::abs(u_g(c))) + " to hold its share " + num(a.c) +
                    " of the load at rest, more than " + num((1.0 - margin) * u_max(c)) + " (" +
                    num(100.0 * (1.0 - margin)) + "% of u_max " + num(u_max(c)) + ")";
        return false;
      }
  }
  return true;
}

ConfigurationTag tagOf(const TeamConfiguration& cfg) {
  return ConfigurationTag{cfg.epoch, cfg.live, cfg.passive};
}

TeamConfiguration configurationOf(const ConfigurationTag& tag, int agents) {
  if (tag.epoch == 0 && tag.live.empty() && tag.passive.empty())
    return TeamConfiguration::initial(agents);
  TeamConfiguration c;
  c.epoch = tag.epoch;
  c.live = tag.live;
  c.passive = tag.passive;
  c.validate(agents);
  return c;
}

}  // namespace cotrans
