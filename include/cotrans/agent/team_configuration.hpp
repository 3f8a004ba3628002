// The team configuration after leader failovers and rejoins (not in the paper, whose roles are
// fixed: docs/controllers.md, "Leader failover"; docs/transport.md, "Failover"). A configuration
// (epoch) is the ordered list of live agents by priority, its first the leader of eq.
// (mpc_minimazation), and the set of passive robots: the robots of dead agents, which their drives
// hold against their own gravity (passiveTorque) and the live agents carry with the object
// (PassiveLoad). Pure functions derive from the immutable TeamTask and a configuration what each
// live agent solves: its role, its FHOCP settings and its renormalized load share.
#pragma once

#include <string>
#include <vector>

#include "cotrans/agent/messages.hpp"
#include "cotrans/agent/team_task.hpp"
#include "cotrans/model/team.hpp"

namespace cotrans {

struct TeamConfiguration {
  int epoch = 0;             ///< 0: the scenario's team; +1 at every failover and rejoin
  std::vector<int> live;     ///< live agents (0-based) by priority; live[0] is the leader
  std::vector<int> passive;  ///< robots of dead agents, ascending

  /// The scenario's team: every agent live in index order (the paper's priorities), epoch 0.
  static TeamConfiguration initial(int agents);
  int leader() const { return live.empty() ? -1 : live.front(); }
  /// Position of agent i in `live` (0 = the leader), or -1 when it is not live.
  int priorityOf(int i) const;
  bool isLive(int i) const { return priorityOf(i) >= 0; }
  bool isPassive(int i) const;
  /// Agent `dead` (live) died: it leaves `live` (the next by priority leads if it led) and its
  /// robot becomes passive; epoch + 1.
  TeamConfiguration without(int dead) const;
  /// Agent `agent` (passive) rejoins as the lowest-priority follower; epoch + 1.
  TeamConfiguration rejoined(int agent) const;
  /// Throws std::invalid_argument unless live and passive partition 0..agents-1 with at least
  /// one live agent and the epoch is non-negative.
  void validate(int agents) const;
  /// "1>2>3 passive {}" style (1-based) for messages.
  std::string describe() const;
  bool operator==(const TeamConfiguration& o) const {
    return epoch == o.epoch && live == o.live && passive == o.passive;
  }
};

/// The configuration as a message carries it (Prediction and AgentStatus over DDS).
ConfigurationTag tagOf(const TeamConfiguration& cfg);
/// A received tag that passed validateConfiguration for a team of `agents`: epoch 0 with empty
/// lists is TeamConfiguration::initial(agents).
TeamConfiguration configurationOf(const ConfigurationTag& tag, int agents);

/// What one live agent solves under a configuration.
struct ConfiguredAgent {
  AgentRole role = AgentRole::kFollower;
  /// The scenario's settings of the agent with the role's fields: a leader's attached volumes
  /// (every other robot's, passive ones included), the joint limits and arm-speed bounds of the
  /// robots it carries (`carried`, in that order); a follower's none of them. num_other_volumes
  /// is unchanged: every other robot's volumes, a passive robot's at its current state.
  AgentOcpSettings settings;
  /// c_i / sum over live agents of c_l: the shares of the live agents sum to 1.
  double c = 1.0;
  /// Leader: the robots whose implied joint positions and arm rates it bounds, the live
  /// followers by priority then the passive robots (a passive robot moves with the object).
  std::vector<int> carried;
};

/// Agent i's role, settings and share under `cfg`. Throws std::invalid_argument when i is not live.
ConfiguredAgent configureAgent(const TeamTask& task, const TeamConfiguration& cfg, int i);

/// Whether the live agents can carry the load of a configuration (the failover's safe-stop test,
/// docs/controllers.md): at the measured team state x, at rest, every live agent's holding wrench
/// u_g,i = J_Oi^-T g~_i(q_i) with its renormalized share (the passive robots hold their own
/// weight: they add no gravity wrench) must lie within (1 - margin) u_max,i. `reason` receives
/// which agent and component fails.
bool canCarry(const TeamTask& task, const TeamConfiguration& cfg, const Eigen::VectorXd& x,
              double margin, std::string* reason = nullptr);

}  // namespace cotrans
