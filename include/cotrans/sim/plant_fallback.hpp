// The plant side of a team whose agents may be late, stalled or dead (docs/transport.md, "The
// plan keeper"): what the plant applies to a robot without its agent's input (PlantFallback: the
// kept plan, the robot's own stop, the brake), the test that a team can be braked from where the
// kept plans end (BrakeCheck), and the decision for the whole team (applyPlantFallbacks). Used by
// the in-process closed loop (sim/closed_loop.hpp) and the DDS plant (sim/dds_team.hpp).
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "cotrans/agent/decentralized_agent.hpp"
#include "cotrans/agent/plan_keeper.hpp"
#include "cotrans/sim/closed_loop.hpp"
#include "cotrans/sim/plant.hpp"
#include "cotrans/sim/scenario.hpp"

namespace cotrans {

/// What the plant applies to agent i's robot at an instant without the agent's input (late,
/// stalled or dead; docs/transport.md, "The plan keeper"): the agent's last received plan
/// shifted by the instants elapsed while it lasts (kept within the input and rate bounds around
/// the input applied last, which matters only when a newer plan replaced the one followed); then
/// the robot's own stop: its FHOCP solved toward rest at the measured object pose (the hold, with
/// the obstacles, the other agents' measured volumes and every bound of the agent's problem), by
/// one real-time iteration per instant (sqp-rti, whatever the agents' solver: bounded cost); and
/// only when that solve is not usable, the brake (agent/fallback.hpp), from the measured state and
/// the input applied last.
class PlantFallback {
 public:
  enum class Kind { kPlanKeeper, kStop, kBrake };
  /// `pool`: that of the robot's own stop solve (a DecentralizedAgent)
  PlantFallback(const Scenario& sc, int id, WorkerPool& pool = WorkerPool::instance());
  /// A received plan (AgentStatus::u_plan, made at instant `sample`); older ones are ignored,
  /// and so is a plan made before the instant the plant last stopped the robot: it was solved
  /// for a team that had not stopped.
  void keep(int sample, std::vector<VecT<double>> inputs) {
    if (sample < stopped_at_) return;
    keeper_.keep(sample, std::move(inputs));
  }
  const PlanKeeper& keeper() const { return keeper_; }
  /// Whether the kept plan has an input for instant j.
  bool hasPlan(int j) const { return keeper_.inputAt(j) != nullptr; }
  /// The input for instant j: u holds the input applied last and receives the one to apply.
  /// With `allow_plan` false the robot stops (its stop, else the brake) even while its kept
  /// plan lasts, and the plan is dropped (applyPlantFallbacks).
  Kind apply(int j, const Eigen::VectorXd& x, VecT<double>& u, bool allow_plan = true);
  /// Input j of the kept plan (hasPlan(j) must hold) within the input set U_i around u, the
  /// input applied last (withinInputSet); u receives it.
  void followPlan(int j, VecT<double>& u) const;

 private:
  const Scenario& sc_;
  WorkerPool* pool_;
  int id_;
  PlanKeeper keeper_;
  std::unique_ptr<DecentralizedAgent> stop_;  ///< the robot's own NMPC, made at the first stop
  int last_stop_ = -1;                        ///< the instant it solved last
  int stopped_at_ = -1;  ///< the first instant of the plant's latest stop of the robot
};

/// The wrench equivalent of passive robot i's torque at the team state x: its task-space gravity
/// g_i (d: robot i's workspace). Logged as the input of a passive robot, and the input applied so
/// far when its agent rejoins (docs/controllers.md, "Leader failover").
VecT<double> passiveWrench(const Scenario& sc, RobotData& d, int i, const Eigen::VectorXd& x);

/// The plant's test before robots without their agent's input follow their kept plans
/// (docs/transport.md, "The plan keeper"): on the controllers' model (RK4 at the plant step, no
/// mismatch), from the team state x, every robot follows its newest kept plan (the robots whose
/// inputs arrived too, with the plans they sent) until the first of them runs out, and then every
/// robot brakes (u = u_g - brake_gain v_O within its input and rate bounds, agent/fallback.hpp)
/// until the team is at rest (every joint speed below kRest) or kMaxBrake seconds passed. The plans
/// pass when every hard constraint holds at every predicted plant state against its true bound
/// (checkHardConstraints) and the team came to rest. A plan is safe for as long as it lasts, but
/// not necessarily afterwards: a plan made for a team in motion may end where nothing can stop
/// it short of an obstacle, and the stop then starts too late. So a plan that fails this test is
/// not followed: the robots without input stop at once, while their stop can still succeed.
class BrakeCheck {
 public:
  static constexpr double kRest = 0.02;     ///< rad/s (or m/s): at rest below it
  static constexpr double kMaxBrake = 4.0;  ///< s: the longest predicted brake
  explicit BrakeCheck(const Scenario& sc);
  /// u: the inputs applied over the last interval (the rate bounds start from them); passive:
  /// one flag per robot (empty: none passive), a passive robot takes its passive torque;
  /// max_plan: the plans are followed for at most that many instants (0: every robot brakes at
  /// once).
  bool plansThenBrakeHold(int j, const Eigen::VectorXd& x, const std::vector<VecT<double>>& u,
                          const std::vector<PlantFallback>& plant_side,
                          const std::vector<char>& passive = {}, int max_plan = 1 << 30);
  /// The last test: the first breach predicted (empty when none), and the predicted instants on
  /// plans and braking.
  const ConstraintReport& lastReport() const { return report_; }
  int planInstants() const { return plan_instants_; }
  double brakeSeconds() const { return brake_s_; }

 private:
  const Scenario& sc_;
  Rk4TeamPlant plant_;
  TeamData td_;
  std::vector<CoupledAgentData> cd_;
  ConstraintReport report_;
  int plan_instants_ = 0;
  double brake_s_ = 0.0;
};

/// What the plant applies at instant j to the robots without their agent's input, decided for
/// the team rather than robot by robot (docs/transport.md, "The plan keeper"). A rigidly
/// coupled team cannot have one robot follow its kept plan while another stops: each planned
/// input assumed the other robots' planned inputs. So the kept plans are applied only while
/// every robot without input still has one; as soon as one of them has none, all of them stop
/// (each its own stop, else the brake) and their kept plans are dropped. missing[i] != 0 marks
/// robot i; kinds[i] receives what was applied to it (left as it was for the others).
/// With `check`, the kept plans must also pass check->plansThenBrakeHold (above; `passive` as
/// there), else the robots without input stop at once, unless braking at once is predicted to
/// breach a constraint sooner than the plans (then the plans are followed and the test is made
/// again at the next instant). Returns whether the check refused the kept plans.
bool applyPlantFallbacks(int j, const Eigen::VectorXd& x, const std::vector<char>& missing,
                         std::vector<PlantFallback>& plant_side, std::vector<VecT<double>>& u,
                         std::vector<PlantFallback::Kind>& kinds, BrakeCheck* check = nullptr,
                         const std::vector<char>& passive = {});

/// "plan-keeper", "plant-stop" or "plant-brake" (solves.csv's fallback column).
const char* toString(PlantFallback::Kind k);
/// The source of an input the plant applied (solves.csv's fallback column): kPlanKeeper,
/// kPlantStop or kPlantBrake.
InputSource inputSourceOf(PlantFallback::Kind kind);
/// Counts an instant the plant applied `kind` to a robot in the transport's statistics
/// (plan_keeper_inputs, plant_stops or plant_brakes).
void countPlantInput(PlantFallback::Kind kind, TransportStats& ts);

}  // namespace cotrans
