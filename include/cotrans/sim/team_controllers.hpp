// The in-process team controllers a ClosedLoop runs (TeamController, sim/closed_loop.hpp): the
// paper's decentralized leader-follower scheme (Section 4) with its faults, and the centralized
// NMPC baseline. runDecentralized and runCentralized are a ClosedLoop run to its end under one of
// them; a user steps one from their own clock (examples/step_by_step.cpp).
#pragma once

#include <memory>
#include <vector>

#include "cotrans/agent/decentralized_agent.hpp"
#include "cotrans/sim/closed_loop.hpp"

namespace cotrans {

/// The paper's scheme in process: one DecentralizedAgent per agent, stepped in priority order at
/// every sampling instant (the leader first; each follower reads the predictions sent before it,
/// Assumption 2). ClosedLoopOptions::stall and ::kill add their faults: the plant's fallbacks
/// for the stalled or dead agent, the team's holds, the leader failover and the rejoin
/// (docs/transport.md). Throws std::invalid_argument for faults that do not fit the team.
/// `scenario` and options.pool (or the shared pool) must outlive the controller.
class DecentralizedTeamController final : public TeamController {
 public:
  DecentralizedTeamController(const Scenario& scenario, const ClosedLoopOptions& options);
  ~DecentralizedTeamController() override;
  DecentralizedTeamController(const DecentralizedTeamController&) = delete;
  DecentralizedTeamController& operator=(const DecentralizedTeamController&) = delete;

  RunResult initialResult() const override;
  void computeInputs(int j, double t, const Eigen::VectorXd& x, std::vector<VecT<double>>& u,
                     RunResult& res) override;
  /// Under the kill fault, the dead agent's robot once the team carries it; else nullptr.
  const std::vector<char>* passive() const override;

  /// Agent i (0: the scenario's leader).
  const DecentralizedAgent& agent(int i) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The centralized NMPC baseline: one FHOCP over every agent's states and inputs
/// (CentralizedController), its first inputs applied at every instant.
class CentralizedTeamController final : public TeamController {
 public:
  /// Throws std::invalid_argument for what the centralized controller does not do (offset-free
  /// control, the stall fault).
  CentralizedTeamController(const Scenario& scenario, const ClosedLoopOptions& options);
  ~CentralizedTeamController() override;
  CentralizedTeamController(const CentralizedTeamController&) = delete;
  CentralizedTeamController& operator=(const CentralizedTeamController&) = delete;

  RunResult initialResult() const override;
  void computeInputs(int j, double t, const Eigen::VectorXd& x, std::vector<VecT<double>>& u,
                     RunResult& res) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The in-process controller of `kind` for the scenario.
std::unique_ptr<TeamController> makeTeamController(const Scenario& scenario, ControllerKind kind,
                                                   const ClosedLoopOptions& options = {});

}  // namespace cotrans
