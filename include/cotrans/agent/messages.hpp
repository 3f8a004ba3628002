// Plain message values exchanged between agents (paper, Section 4): after each solve an agent
// transmits its predicted q^, q^dot over the horizon; the leader also transmits the object's
// predicted pose x_O1 and velocity v_O1.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cotrans/common/types.hpp"

namespace cotrans {

/// The team configuration a sample was made in (docs/transport.md, "Failover";
/// agent/team_configuration.hpp): its epoch, the live agents by priority (live[0] the leader) and
/// the passive robots, 0-based. Epoch 0 with both lists empty stands for the scenario's team
/// (every agent live in index order), what a sender that knows no failover sends.
struct ConfigurationTag {
  int epoch = 0;
  std::vector<int> live;
  std::vector<int> passive;
};

struct Prediction {
  int sender = 0;                           ///< agent index (0 = leader)
  long sequence = 0;                        ///< per-sender counter
  int sample = 0;                           ///< sampling instant j the prediction starts at
  double stamp = 0.0;                       ///< t_j in seconds
  std::vector<VecJ<double>> q_hat, qd_hat;  ///< nodes k = 0..N
  std::vector<VecT<double>> x_O, v_O;       ///< leader only: x_O1(q^_k), v_O1(q^_k, q^dot_k)
  std::uint64_t scenario_digest = 0;        ///< DDS: the sender's scenario (docs/transport.md)
  ConfigurationTag configuration;           ///< DDS: the configuration the plan was made in
};

/// The plant's measured team state at sampling instant j (Assumption 2: every agent measures
/// every agent's state). Sent by the plant process to the agent processes.
struct MeasuredState {
  int sample = 0;      ///< sampling instant j
  double stamp = 0.0;  ///< t_j in seconds
  Eigen::VectorXd x;   ///< the team state [q_1; qd_1; ...; q_N; qd_N] (TeamModel layout)
  Eigen::VectorXd u;   ///< the inputs applied over [t_j-1, t_j): [u_1; ...; u_N]
  /// Whose input that was, per agent (docs/transport.md, "The plan keeper"): 0 the agent's own,
  /// 1 its kept plan, 2 the plant's stop, 3 the brake, 4 passive (its drives' torque: the agent
  /// is dead, docs/transport.md, "Failover"). Empty: not said (the final message).
  std::vector<int> applied;
  bool done = false;                  ///< the run is over: the agents exit
  std::uint64_t scenario_digest = 0;  ///< DDS: the plant's scenario
  /// The object goal x_des in effect from this instant on (dim m; the scenario's goal until a
  /// Goal was applied; empty in the final message): every agent's goal from this instant.
  Eigen::VectorXd x_des;
  std::int64_t goal_id = 0;  ///< the id of the Goal that set x_des (0: the scenario's goal)
};

/// An agent's input for instant j and its solver's report, sent to the plant process.
struct AgentStatus {
  int sender = 0;  ///< agent index (0 = leader)
  int sample = 0;  ///< the instant j the input is for
  double stamp = 0.0;
  VecT<double> u;  ///< the task-space wrench applied over [t_j, t_j + h), dim m
  /// The plan's inputs u_0..u_{K-1} for instants j..j+K-1 (K <= the agent's horizon N; empty:
  /// no plan, the agent braked), each dim m: what the plant applies while a later input is late
  /// or missing (agent/plan_keeper.hpp)
  std::vector<VecT<double>> u_plan;
  double solve_ms = 0, preparation_ms = 0, feedback_ms = 0;
  int iterations = 0;
  std::string solver_status;  ///< toString(SolveStatus)
  std::string fallback;       ///< toString(InputSource): none, recovery, shifted-plan, brake, hold
  double tracking_residual = 0.0;
  bool infeasible = false;
  bool leader_plan_infeasible = false;
  bool holding = false;         ///< the agent holds the team (a peer is missing or stale)
  int stale_predictions = 0;    ///< higher-priority predictions read shifted at j
  int missing_predictions = 0;  ///< higher-priority predictions too old or absent at j
  /// fault injector and receiver events since the previous status (docs/transport.md)
  int sent = 0, dropped = 0, delayed = 0, duplicated = 0, reordered = 0;
  int duplicates_ignored = 0, out_of_order_ignored = 0;
  /// samples the agent dropped as invalid since the previous status, per RejectReason
  /// (comm/validation.hpp)
  std::vector<int> rejected;
  std::uint64_t scenario_digest = 0;  ///< DDS: the agent's scenario
  ConfigurationTag configuration;     ///< DDS: the configuration the input was computed in
};

/// A process's announcement of itself and the scenario it runs (DDS topic rt/cotrans/hello).
struct Hello {
  int sender = -1;  ///< -1 the plant, else the agent index
  std::uint64_t scenario_digest = 0;
  std::string scenario;  ///< the scenario's name
  std::string source;    ///< where it was loaded from
};

/// A new object goal for the running team from any node (DDS topic rt/cotrans/goal;
/// docs/transport.md, "ROS 2 out of the box"): the plant checks it and, when it is valid, every
/// agent steers the object to it from the next sampling instant on.
struct Goal {
  std::int64_t id = 0;        ///< the sender's id of the goal
  std::vector<double> x_des;  ///< the goal pose in the task's coordinates (valid: dim m)
};

/// Where agents publish and read predictions. Implementations: in-process (here), DDS (later).
class PredictionChannel {
 public:
  virtual ~PredictionChannel() = default;
  virtual void publish(const Prediction& p) = 0;
  /// The newest prediction of `sender`, if any arrived.
  virtual std::optional<Prediction> latest(int sender) const = 0;
};

/// Perfect, instantaneous communication (the paper's Assumption 2).
class InProcessChannel final : public PredictionChannel {
 public:
  void publish(const Prediction& p) override { last_[p.sender] = p; }
  std::optional<Prediction> latest(int sender) const override {
    const auto it = last_.find(sender);
    if (it == last_.end()) return std::nullopt;
    return it->second;
  }

 private:
  std::map<int, Prediction> last_;
};

}  // namespace cotrans
