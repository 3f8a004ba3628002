// The decentralized team as processes on DDS (library cotrans_dds; docs/transport.md): the
// plant process integrates the team and publishes the measured state at every sampling instant;
// each agent process runs its DecentralizedAgent (the same code as the in-process loop) on the
// messages it has, in priority order, and sends its input back. Where the paper assumes
// perfect communication (Assumption 2), the agents detect stale or missing predictions and dead
// or silent peers through the DDS QoS and fall back safely (the shifted last prediction while
// fresh enough, else the team holds: each agent solves toward rest with every constraint). The
// plant runs a robot whose input is late or missing on its agent's kept plan, then stops it
// with that agent's own FHOCP (PlantFallback, sim/plant_fallback.hpp); in paced mode it
// does not wait for the inputs at all.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "cotrans/comm/dds.hpp"
#include "cotrans/comm/faults.hpp"
#include "cotrans/sim/closed_loop.hpp"
#include "cotrans/sim/scenario.hpp"

namespace cotrans {

struct DdsTeamOptions {
  DdsConfig dds;  ///< domain, interface, discovery peers
  /// The digest of the team's effective scenario (scenarioDigest, io/scenario_yaml.hpp; not 0):
  /// every process announces it and refuses samples and peers with another one.
  std::uint64_t scenario_digest = 0;
  std::string solver = "ipopt";
  /// Deterministic mode: every agent waits for the higher-priority predictions of the same
  /// sampling instant (lock-step on the sample index); the run reproduces the in-process run.
  bool lockstep = false;
  /// Real-time mode: agent i waits at most i * agent_deadline_s after the measured state for the
  /// higher-priority predictions of the instant, then acts on the messages it has.
  double agent_deadline_s = 0.05;
  /// A higher-priority prediction at most this many instants old is read shifted; older or
  /// absent, the team holds.
  int max_prediction_age = 3;
  /// The longest any process waits for one message (startup, a lock-step prediction, the
  /// measured state): nothing blocks forever.
  double timeout_s = 30.0;
  /// Real-time mode: the plant waits at most this long for a live agent's input of an instant;
  /// without it, it brakes that agent's robot for the instant.
  double input_timeout_s = 2.0;
  double lease_s = 0.5;     ///< LIVELINESS lease of every writer
  double deadline_s = 1.0;  ///< DEADLINE period of every reader
  FaultModel faults;        ///< applied to the predictions each agent sends
  /// The stall fault (comm/faults.hpp), in simulated time: the stalled agent sends nothing at
  /// the instants it covers (factor 1), or its solves take `factor` times longer (paced only).
  /// Every process of the team gets it: the plant does not wait for a stalled input.
  StallFault stall;
  /// Paced mode (> 0): the plant advances simulated time at `pace` times wall-clock speed (1:
  /// the robot's own period h per h of wall time) and does not wait for the agents: at each
  /// sampling instant it applies the inputs that arrived within h / pace wall seconds of the
  /// state, and for a missing one the agent's kept plan, then the brake. 0: lock-step or real
  /// time as above (the plant waits for the inputs).
  double pace = 0.0;
  /// Leader failover over DDS (docs/transport.md, "Failover"): an agent whose prediction writer
  /// lost its liveliness (only that: a live agent whose predictions are late holds the team by the
  /// fallback rules) is dropped from the team configuration at the next sampling instant, the
  /// next agent by priority leading if it led, its robot passive; every process switches to the
  /// highest epoch it has seen, at a sampling instant; an agent that finds itself passive in it
  /// (a restarted process) rejoins as the lowest-priority follower. Off: a dead agent holds the
  /// team until it is back (the fallback rules).
  bool failover = false;
  /// Failover: the live agents' holding wrenches must lie within (1 - carry_margin) of their input
  /// bounds under the new configuration (canCarry), else the team comes to a safe stop.
  double carry_margin = 0.2;
  /// Agent (>= 0): a restarted process that joins the running team only at the first measured
  /// state of simulated time t >= join_at_s (silent before: `run --restart-at`).
  double join_at_s = -1.0;
  /// Plant, lock-step (>= 0): at the first instant t >= rejoin_at_s the plant also waits for the
  /// inputs of the passive agents (the restarted one rejoins then: `run --restart-at`).
  double rejoin_at_s = -1.0;
  /// Agent: called with the simulated time t_j of every measured state it acts on, before it
  /// acts (the CLI's paced kill fault: `run --kill-agent` with --pace kills in simulated time).
  std::function<void(double t)> on_state;
  /// --security: the SROS2-style keystore of DDS Security (scripts/make-dds-security.sh);
  /// empty: off. Each process uses its role's enclave (plantEnclave(), agentEnclave(id)), or
  /// --enclave.
  std::string security_keystore;
  std::string security_enclave;
  /// Throws std::invalid_argument naming the option when a value is out of range.
  void validate() const;
};

/// "0x" and 16 hex digits.
std::string digestText(std::uint64_t digest);
/// The dimensions every received sample is validated against (comm/validation.hpp), and the
/// scenario's digest.
TeamShape teamShape(const Scenario& scenario, std::uint64_t digest);

/// The stop flag the processes poll (set by SIGINT/SIGTERM handlers of the CLI).
std::atomic<bool>& ddsStopRequested();

/// Runs agent `id` (0-based) until the plant says the run is over. Returns 0 then, 1 when a
/// stop was requested; throws std::runtime_error when a wait times out (no measured state, a
/// lock-step prediction) and on a DDS or model error.
int runDdsAgent(const Scenario& scenario, int id, const DdsTeamOptions& options);

/// Runs the plant: waits for the N agents, then the closed loop with their inputs; fills
/// RunResult::transport. The plant's measurements are simulateClosedLoop's.
RunResult runDdsPlant(const Scenario& scenario, const DdsTeamOptions& options,
                      const ClosedLoopOptions& loop = {});

}  // namespace cotrans
