#include "cotrans/io/results.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "cotrans/io/files.hpp"
#include "cotrans/model/robot_algorithms.hpp"
#include "cotrans/sim/cost_unit.hpp"

namespace cotrans {

namespace {

using Json = nlohmann::ordered_json;

// names of the task components: pose coordinates (x-y-z Euler angles phi, theta, psi), velocity
// and input (wrench) components
const char* poseName(TaskComponent c) {
  static const char* const k[] = {"x", "y", "z", "phi", "theta", "psi"};
  return k[static_cast<int>(c)];
}
const char* velocityName(TaskComponent c) {
  static const char* const k[] = {"vx", "vy", "vz", "wx", "wy", "wz"};
  return k[static_cast<int>(c)];
}
const char* wrenchName(TaskComponent c) {
  static const char* const k[] = {"fx", "fy", "fz", "mx", "my", "mz"};
  return k[static_cast<int>(c)];
}

// a number as it is; JSON has no inf or nan, so a non-finite value (an infinite bound) is the
// string "inf", "-inf" or "nan": never null, which stands for a missing value only
Json num(double v) {
  if (std::isfinite(v)) return v;
  if (std::isnan(v)) return "nan";
  return v > 0 ? "inf" : "-inf";
}

// an extremum of the run, or null when it is missing (there was no pair to measure)
Json missingOr(bool missing, double v) {
  return missing ? Json(nullptr) : num(v);
}

Json vec(const Eigen::Ref<const Eigen::VectorXd>& v) {
  Json a = Json::array();
  for (Eigen::Index k = 0; k < v.size(); ++k) a.push_back(num(v(k)));
  return a;
}

// agents with at least one volume: inter-agent pairs exist from two of them
int agentsWithVolumes(const TeamModel& team) {
  int n = 0;
  for (const RobotModel& r : team.robots) {
    std::size_t v = 0;
    for (const Link& l : r.links) v += l.volumes.size();
    n += v > 0 ? 1 : 0;
  }
  return n;
}

// some agent has an arm-speed bound (measure() in sim/closed_loop.cpp takes the same ones)
bool anyArmSpeedBound(const TeamModel& team) {
  for (const RobotModel& r : team.robots)
    if (!r.arm_joints.empty() && std::isfinite(r.arm_speed_limit)) return true;
  return false;
}

int maxOf(const std::vector<int>& v) {
  return v.empty() ? 0 : *std::max_element(v.begin(), v.end());
}

// every hard constraint of the run against its true bound (sim/constraint_monitor.hpp)
Json constraintsJson(const ConstraintReport& c) {
  Json j;
  j["all_held"] = c.allHeld();
  j["tolerance"] = ConstraintReport::kTolerance;
  j["states_checked"] = c.states_checked;
  j["intervals_checked"] = c.intervals_checked;
  Json v = Json::array();
  for (const ConstraintViolation& e : c.violations) {
    Json row;
    row["name"] = constraintName(e.kind);
    row["agent"] = e.agent;
    if (e.kind == ConstraintKind::kObstacleClearance) row["obstacle"] = e.other;
    if (e.kind == ConstraintKind::kAgentClearance) row["other_agent"] = e.other;
    if (e.index >= 0)
      row[e.kind == ConstraintKind::kInput || e.kind == ConstraintKind::kInputRate ||
                  e.kind == ConstraintKind::kObjectPitch
              ? "task_row"
              : "joint"] = e.index + 1;
    row["bound_type"] = e.upper ? "upper" : "lower";
    row["bound"] = e.bound;
    row["worst"] = std::isfinite(e.worst)
                       ? Json(e.worst)
                       : Json(std::isnan(e.worst) ? "nan" : (e.worst > 0 ? "inf" : "-inf"));
    row["worst_excess"] = std::isfinite(e.worst) ? Json(e.excess()) : Json(nullptr);
    row["worst_t"] = e.worst_t;
    row["first_t"] = e.first_t;
    row["last_t"] = e.last_t;
    row["count"] = e.count;
    row["count_of"] = e.kind == ConstraintKind::kInput || e.kind == ConstraintKind::kInputRate
                          ? "sampling intervals"
                          : "plant states";
    v.push_back(row);
  }
  j["violations"] = v;
  return j;
}

// the base: the link moved by the joint before the first arm joint (the last base joint)
int baseLink(const RobotModel& r) {
  if (r.arm_joints.empty()) return 0;
  return std::max(0, *std::min_element(r.arm_joints.begin(), r.arm_joints.end()) - 1);
}

}  // namespace

MeasuredExtrema measuredExtrema(const Scenario& sc, const RunResult& r) {
  MeasuredExtrema m;
  m.any = !r.samples.empty();
  m.obstacle = m.any && !sc.obstacles().empty();
  m.agent_pair = m.any && agentsWithVolumes(sc.team()) >= 2;
  m.arm_speed = m.any && anyArmSpeedBound(sc.team());
  for (const RobotModel& rb : sc.team().robots)
    for (const Joint& jt : rb.joints) {
      m.torque = m.torque || (m.any && std::isfinite(jt.effort_limit));
      m.torque_rate = m.torque_rate || (m.any && std::isfinite(jt.effort_rate_limit));
    }
  return m;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double last = static_cast<double>(v.size() - 1);
  return v[static_cast<std::size_t>(std::clamp(p * last, 0.0, last))];
}

namespace {

// the run as a whole: what ran, how long, and how it ended
void addRunHeader(Json& j, const Scenario& sc, const RunResult& r) {
  const ObjectModel& obj = sc.team().object;
  const int m = sc.team().m();
  j["scenario"] = sc.name();
  j["controller"] = r.controller;
  j["solver"] = r.solver;
  j["plant"] = r.plant;
  j["steps"] = r.steps;
  j["sampling_period_s"] = sc.dt();
  j["plant_dt_s"] = sc.plant_dt();
  j["sim_time_s"] = r.sim_time_s;
  j["wall_time_s"] = r.wall_time_s;
  const MachineInfo machine = machineInfo();  // beside every absolute time: what it ran on
  j["machine"] = {{"cpu", machine.cpu}, {"cores", machine.cores}};
  j["plant_failed"] = r.plant_failed;
  // stopped early by a signal: the summary of what ran until then
  j["interrupted"] = r.interrupted;
  j["interrupted_by"] = r.interrupted ? Json(r.interrupted_by) : Json(nullptr);
  j["plant_error"] = r.plant_failed ? Json(r.plant_error) : Json(nullptr);

  Json comps = Json::array();
  for (int k = 0; k < m; ++k) comps.push_back(poseName(obj.task[static_cast<std::size_t>(k)]));
  j["task_components"] = comps;
}

// times in ms (one per solve) in the cost unit unit_s (sim/cost_unit.hpp): model evaluations;
// null when the unit was not measured
Json inEvaluations(const std::vector<double>& ms, double unit_s, bool with_max) {
  if (!(unit_s > 0.0)) return nullptr;
  const double k = 1e-3 / unit_s;
  Json j = {{"p50", k * percentile(ms, 0.5)}, {"p99", k * percentile(ms, 0.99)}};
  if (with_max) j["max"] = k * percentile(ms, 1.0);
  return j;
}

// the solves' cost in model evaluations: the solve, its parts, the prefetched preparation
// apart, and each solve with its prefetch
void addCostInEvaluations(Json& aj, const AgentRunStats& a) {
  const double unit = a.model_evaluation_s;
  aj["model_evaluation_us"] = unit > 0.0 ? Json(1e6 * unit) : Json(nullptr);
  aj["solve_cost_evaluations"] = inEvaluations(a.solve_ms, unit, true);
  aj["preparation_cost_evaluations"] = inEvaluations(a.preparation_ms, unit, false);
  aj["feedback_cost_evaluations"] = inEvaluations(a.feedback_ms, unit, false);
  aj["prefetch_cost_evaluations"] = inEvaluations(a.prefetch_ms, unit, false);
  std::vector<double> with = a.solve_ms;
  for (std::size_t k = 0; k < with.size() && k < a.prefetch_ms.size(); ++k)
    with[k] += a.prefetch_ms[k];
  aj["solve_with_prefetch_cost_evaluations"] = inEvaluations(with, unit, true);
}

// one agent's solves: counts, times and iterations
Json agentJson(const AgentRunStats& a, std::size_t i) {
  std::vector<double> its(a.iterations.begin(), a.iterations.end());
  Json aj;
  aj["agent"] = i + 1;
  aj["role"] = !a.role.empty() ? a.role : (i == 0 ? "leader" : "follower");
  aj["solves"] = a.solve_ms.size();
  aj["solve_time_ms"] = {{"p50", percentile(a.solve_ms, 0.5)},
                         {"p99", percentile(a.solve_ms, 0.99)},
                         {"max", percentile(a.solve_ms, 1.0)}};
  aj["iterations"] = {{"p50", percentile(its, 0.5)}, {"max", maxOf(a.iterations)}};
  aj["preparation_time_ms"] = {{"p50", percentile(a.preparation_ms, 0.5)},
                               {"p99", percentile(a.preparation_ms, 0.99)}};
  aj["feedback_time_ms"] = {{"p50", percentile(a.feedback_ms, 0.5)},
                            {"p99", percentile(a.feedback_ms, 0.99)}};
  // the preparation done ahead in the background, outside solve_time_ms
  aj["prefetch_time_ms"] = {{"p50", percentile(a.prefetch_ms, 0.5)},
                            {"p99", percentile(a.prefetch_ms, 0.99)}};
  addCostInEvaluations(aj, a);
  aj["failures"] = a.failures;
  aj["infeasible"] = a.infeasible;
  aj["fallbacks"] = a.fallbacks;
  aj["brakes"] = a.brakes;
  aj["recoveries"] = a.recoveries;
  aj["infeasible_leader_plans"] = a.infeasible_leader_plans;
  aj["max_tracking_residual"] = a.max_tracking_residual;
  return aj;
}

Json agentsJson(const RunResult& r) {
  Json agents = Json::array();
  for (std::size_t i = 0; i < r.agents.size(); ++i) agents.push_back(agentJson(r.agents[i], i));
  return agents;
}

// the object at the start and the end, and the final tracking error (null: no samples)
void addObjectEndpoints(Json& j, const Scenario& sc, const RunResult& r) {
  const ObjectModel& obj = sc.team().object;
  const int m = sc.team().m();
  if (!r.samples.empty()) {
    const TrajectorySample& first = r.samples.front();
    const TrajectorySample& last = r.samples.back();
    double pos = 0.0, ang = 0.0, lin = 0.0, rot = 0.0;
    for (int k = 0; k < m; ++k) {
      const bool linear = obj.taskRow(k) < 3;
      const double e = last.e[0](k), v = last.e[0](m + k);
      (linear ? pos : ang) += e * e;
      (linear ? lin : rot) += v * v;
    }
    j["final_error"] = {{"position_m", std::sqrt(pos)},
                        {"orientation_rad", std::sqrt(ang)},
                        {"velocity", std::sqrt(lin + rot)},
                        {"linear_velocity_m_s", std::sqrt(lin)},
                        {"angular_velocity_rad_s", std::sqrt(rot)}};
    j["x_O_start"] = vec(first.x_O);
    j["x_O_final"] = vec(last.x_O);
  } else {
    j["final_error"] = nullptr;
    j["x_O_start"] = nullptr;
    j["x_O_final"] = nullptr;
  }
}

// convergence, the constraints and the closed-loop cost
void addOutcome(Json& j, const Scenario& sc, const RunResult& r) {
  // the goal in effect at the end: the scenario's, or the last one applied over DDS
  j["x_O_goal"] = r.transport.goal.empty() ? vec(sc.x_des()) : Json(r.transport.goal);
  j["converged"] = r.converged;
  j["constraints"] = constraintsJson(r.constraints);
  j["time_to_converge_s"] = r.converged ? num(r.time_to_converge_s) : Json(nullptr);
  j["closed_loop_cost"] = {{"tracking", r.closed_loop_tracking_cost},
                           {"input", r.closed_loop_input_cost},
                           {"total", r.closed_loop_tracking_cost + r.closed_loop_input_cost}};
  j["converged_position_m"] = sc.converged_position();
  j["converged_orientation_rad"] = sc.converged_orientation();
}

// the run's extrema of clearances, margins and inputs
void addExtrema(Json& j, const Scenario& sc, const RunResult& r) {
  // missing (null) only where there was nothing to measure: no obstacle, fewer than two agents
  // with volumes, no arm-speed bound; a measured value is written as it is, however large
  const MeasuredExtrema me = measuredExtrema(sc, r);
  const bool measured = me.any;
  const bool no_obstacle = !me.obstacle;
  const bool no_agent_pair = !me.agent_pair;
  j["min_obstacle_clearance_m"] = missingOr(no_obstacle, r.min_obstacle_clearance_m);
  j["min_inter_agent_clearance_m"] = missingOr(no_agent_pair, r.min_inter_agent_clearance_m);
  j["min_obstacle_separation"] = missingOr(no_obstacle, r.min_obstacle_separation);
  j["min_agent_separation"] = missingOr(no_agent_pair, r.min_agent_separation);
  j["separation_bound"] = sc.settingsOf(0).clearance;
  j["max_abs_input"] = r.max_abs_input;
  j["input_bound"] = vec(sc.settingsOf(0).u_max);
  j["min_singularity_margin"] = missingOr(!measured, r.min_singularity_margin);
  j["min_arm_speed_margin"] = missingOr(!me.arm_speed, r.min_arm_speed_margin);
  // Problem 1's joint inputs: tau_bar - |tau|, tau_dot_bar - |tau_dot| (N m or N; null: no
  // joint has the bound)
  j["min_torque_margin"] = missingOr(!me.torque, r.min_torque_margin);
  j["min_torque_rate_margin"] = missingOr(!me.torque_rate, r.min_torque_rate_margin);
  j["max_obstacle_function"] = missingOr(no_obstacle, r.max_obstacle_function);
  j["max_grasp_inconsistency"] = r.max_grasp_inconsistency;
}

// the goals sent to the running team (dds: rt/cotrans/goal) and the one in effect at the end
Json goalsJson(const TransportStats& t) {
  Json rejected = Json::object();
  for (const auto& [reason, n] : t.goals_rejected) rejected[reason] = n;
  Json last = nullptr;
  if (!t.goal.empty())
    last = {{"id", t.goal_id},
            {"x_des", t.goal},
            {"t_s", t.goal_time_s >= 0.0 ? Json(t.goal_time_s) : Json(nullptr)}};
  return {{"received", t.goals_received},
          {"applied", t.goals_applied},
          {"rejected", rejected},
          {"final", last}};
}

// the transport of the team's messages: faults, receptions, fallbacks, failover, QoS
Json transportJson(const TransportStats& t) {
  Json lost = Json::array();
  for (int a : t.lost_agents) lost.push_back(a);
  Json by_reason = Json::object(), by_process = Json::object();
  long rejected = 0;
  for (int k = 0; k < kRejectReasons; ++k) {
    by_reason[toString(static_cast<RejectReason>(k))] = t.rejected[static_cast<std::size_t>(k)];
    rejected += t.rejected[static_cast<std::size_t>(k)];
  }
  for (const auto& [who, n] : t.rejected_by) by_process[who] = n;
  Json configurations = Json::array();
  for (const auto& [at, what] : t.configurations)
    configurations.push_back({{"t_s", at}, {"configuration", what}});
  char digest[24];
  std::snprintf(digest, sizeof digest, "0x%016llx",
                static_cast<unsigned long long>(t.scenario_digest));
  return {
      {"transport", t.transport},
      {"mode", t.mode.empty() ? Json(nullptr) : Json(t.mode)},
      {"domain", t.domain >= 0 ? Json(t.domain) : Json(nullptr)},
      // in process: what a DDS team would have put on the wire (comm/wire_size.hpp)
      {"prediction_bytes", t.transport == "in-process" ? Json(t.prediction_bytes) : Json(nullptr)},
      {"faults",
       {{"predictions_sent", t.predictions_sent},
        {"dropped", t.dropped},
        {"delayed", t.delayed},
        {"duplicated", t.duplicated},
        {"reordered", t.reordered},
        {"agent_kills", t.agent_kills},
        {"agent_restarts", t.agent_restarts},
        {"stall", t.stall.any() ? Json{{"agent", t.stall.agent + 1},
                                       {"at_s", t.stall.at_s},
                                       {"for_s", t.stall.for_s},
                                       {"factor", t.stall.factor},
                                       {"stalled_instants", t.stalled_instants}}
                                : Json(nullptr)}}},
      {"received",
       {{"duplicates_ignored", t.duplicates_ignored},
        {"out_of_order_ignored", t.out_of_order_ignored},
        {"stale_predictions", t.stale_predictions},
        {"missing_predictions", t.missing_predictions}}},
      {"fallbacks",
       {{"agent_holds", t.agent_holds},
        {"team_hold_samples", t.team_hold_samples},
        {"plan_keeper_inputs", t.plan_keeper_inputs},
        {"plant_stops", t.plant_stops},
        {"kept_plans_refused", t.kept_plans_refused},
        {"plant_brakes", t.plant_brakes}}},
      {"inputs",
       {{"deadlines_missed", t.input_deadlines_missed},
        {"late_inputs", t.late_inputs},
        {"plant_overruns", t.plant_overruns}}},
      {"failover",
       {{"kill", t.kill.any() ? Json{{"agent", t.kill.agent + 1},
                                     {"at_s", t.kill.at_s},
                                     {"restart_at_s", t.kill.restarts() ? Json(t.kill.restart_at_s)
                                                                        : Json(nullptr)}}
                              : Json(nullptr)},
        {"failovers", t.failovers},
        {"failover_times_s", t.failover_times_s},
        {"rejoins", t.rejoins},
        {"rejoin_times_s", t.rejoin_times_s},
        {"epoch", t.epoch},
        {"configurations", configurations},
        {"passive_instants", t.passive_instants},
        {"safe_stop", t.safe_stop},
        {"safe_stop_time_s", t.safe_stop ? Json(t.safe_stop_time_s) : Json(nullptr)},
        {"safe_stop_reason", t.safe_stop ? Json(t.safe_stop_reason) : Json(nullptr)}}},
      {"pace", t.pace > 0.0 ? Json(t.pace) : Json(nullptr)},
      {"qos", {{"liveliness_lost", t.liveliness_lost}, {"deadlines_missed", t.deadlines_missed}}},
      {"lost_agents", lost},
      {"rejected_samples",
       {{"total", rejected}, {"by_reason", by_reason}, {"by_process", by_process}}},
      {"scenario_digest", t.scenario_digest != 0 ? Json(digest) : Json(nullptr)},
      {"goals", goalsJson(t)}};
}

// the agents' solves summed over the team
void addSolveTotals(Json& j, const RunResult& r) {
  int infeasible = 0, fallbacks = 0, failures = 0, recoveries = 0;
  for (const AgentRunStats& a : r.agents) {
    infeasible += a.infeasible;
    fallbacks += a.fallbacks;
    failures += a.failures;
    recoveries += a.recoveries;
  }
  j["infeasible_solves"] = infeasible;
  j["fallbacks"] = fallbacks;
  j["failures"] = failures;
  j["recoveries"] = recoveries;  // fallbacks that applied a recovery solve
}

// the obstacles and the object's volume
void addGeometry(Json& j, const Scenario& sc) {
  Json obs = Json::array();
  for (const Ellipsoid& o : sc.obstacles()) {
    Json R = Json::array();
    for (int row = 0; row < 3; ++row) R.push_back(vec(o.R.row(row).transpose()));
    obs.push_back({{"center", vec(o.center)}, {"semi_axes", vec(o.semi_axes)}, {"R", R}});
  }
  j["obstacles"] = obs;
  j["object_volume_semi_axes"] = vec(sc.team().object.volume.semi_axes);
}

// the plant: its settings, and how far its soft grasps are from rigid (null: rigid grasps)
void addPlant(Json& j, const Scenario& sc, const RunResult& r) {
  j["weld_violation"] = r.has_welds ? Json{{"max_position_m", r.max_weld_position_m},
                                           {"max_angle_rad", r.max_weld_angle_rad}}
                                    : Json(nullptr);
  const PlantSpec& ps = sc.spec().plant;
  j["plant_settings"] = {{"type", ps.type},
                         {"timestep_s", sc.plant_dt()},
                         {"mujoco_timestep_s", ps.mujoco_timestep},
                         {"weld_solref", vec(ps.weld_solref)},
                         {"weld_solimp", vec(ps.weld_solimp)},
                         {"joint_damping", ps.joint_damping},
                         {"joint_friction", ps.joint_friction},
                         {"mismatch",
                          {{"mass_scale", ps.mismatch.mass_scale},
                           {"inertia_scale", ps.mismatch.inertia_scale},
                           {"range", ps.mismatch.range}}},
                         {"noise", {{"q", ps.noise_q}, {"qd", ps.noise_qd}}},
                         {"seed", ps.seed}};
}

}  // namespace

std::string summaryJson(const Scenario& sc, const RunResult& r) {
  // ordered_json: the keys appear in the text in the order they are set here
  Json j;
  addRunHeader(j, sc, r);
  j["agents"] = agentsJson(r);
  addObjectEndpoints(j, sc, r);
  addOutcome(j, sc, r);
  addExtrema(j, sc, r);
  j["transport"] = transportJson(r.transport);
  addSolveTotals(j, r);
  addGeometry(j, sc);
  addPlant(j, sc, r);
  // replace: a string that is not UTF-8 (a plant's error message) cannot make the dump throw
  return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

void writeSummaryJson(const Scenario& sc, const RunResult& r, const std::filesystem::path& path) {
  AtomicFile f(path);
  f.stream() << summaryJson(sc, r);
  f.commit();
}

std::vector<std::string> trajectoryCsvColumns(const Scenario& sc) {
  const ObjectModel& obj = sc.team().object;
  std::vector<std::string> c{"t"};
  for (TaskComponent k : obj.task) c.push_back(std::string("x_O_") + poseName(k));
  for (TaskComponent k : obj.task) c.push_back(std::string("v_O_") + velocityName(k));
  for (int i = 0; i < sc.team().agents(); ++i) {
    const std::string a = std::to_string(i + 1);
    const int n = sc.team().robots[static_cast<std::size_t>(i)].nq();
    for (int k = 0; k < n; ++k) c.push_back("q" + a + "_" + std::to_string(k + 1));
    for (int k = 0; k < n; ++k) c.push_back("qd" + a + "_" + std::to_string(k + 1));
    for (TaskComponent k : obj.task) c.push_back("u" + a + "_" + wrenchName(k));
    for (TaskComponent k : obj.task) c.push_back("e" + a + "_" + poseName(k));
    for (TaskComponent k : obj.task) c.push_back("e" + a + "_" + velocityName(k));
    for (const char* x : {"x", "y", "z"}) c.push_back("pE" + a + "_" + x);
    for (const char* x : {"x", "y", "z"}) c.push_back("pB" + a + "_" + x);
  }
  for (const char* k :
       {"obstacle_separation", "agent_separation", "singularity_margin", "arm_speed_margin",
        "obstacle_function", "grasp_inconsistency", "obstacle_clearance_m", "agent_clearance_m",
        "weld_position_m", "weld_angle_rad"})
    c.push_back(k);
  return c;
}

void writeSolvesCsv(const Scenario& sc, const RunResult& r, const std::filesystem::path& path) {
  AtomicFile file(path);
  std::ostream& f = file.stream();
  f << std::setprecision(12);
  f << "t,solver,role,solve_ms,iterations,status,fallback,tracking_residual,preparation_ms,"
       "feedback_ms,prefetch_ms\n";
  for (std::size_t i = 0; i < r.agents.size(); ++i) {
    const AgentRunStats& a = r.agents[i];
    for (std::size_t k = 0; k < a.solve_ms.size(); ++k) {
      f << static_cast<double>(k) * sc.dt() << ',' << i + 1 << ','
        << (a.role.empty() ? std::string("agent") : a.role) << ',' << a.solve_ms[k] << ','
        << (k < a.iterations.size() ? a.iterations[k] : 0) << ',' << a.statusName(k) << ','
        << (k < a.source.size() ? toString(a.source[k]) : "") << ','
        << (k < a.tracking_residual.size() ? a.tracking_residual[k] : 0.0) << ','
        << (k < a.preparation_ms.size() ? a.preparation_ms[k] : 0.0) << ','
        << (k < a.feedback_ms.size() ? a.feedback_ms[k] : 0.0) << ','
        << (k < a.prefetch_ms.size() ? a.prefetch_ms[k] : 0.0) << "\n";
    }
  }
  file.commit();
}

void writePlansCsv(const Scenario& sc, const RunResult& r, const std::filesystem::path& path) {
  AtomicFile file(path);
  std::ostream& f = file.stream();
  f << std::setprecision(9);
  f << "t,agent,node,pE_x,pE_y,pE_z,pO_x,pO_y,pO_z\n";
  const TeamModel& team = sc.team();
  std::vector<RobotData> rd;
  for (const RobotModel& rm : team.robots) rd.emplace_back(rm);
  for (const PlanRecord& p : r.plans) {
    const auto i = static_cast<std::size_t>(p.agent);
    if (i >= rd.size()) continue;
    for (std::size_t k = 0; k < p.q.size(); ++k) {
      forwardKinematics(team.robots[i], rd[i], p.q[k]);
      const Eigen::Vector3d p_O = rd[i].p_E + rd[i].R_E * team.grasps[i].p_EO;
      f << p.t << ',' << i + 1 << ',' << k << ',' << rd[i].p_E.x() << ',' << rd[i].p_E.y() << ','
        << rd[i].p_E.z() << ',' << p_O.x() << ',' << p_O.y() << ',' << p_O.z() << '\n';
    }
  }
  file.commit();
}

Eigen::MatrixXd trajectoryTable(const Scenario& sc, const RunResult& r) {
  const Eigen::Index cols = static_cast<Eigen::Index>(trajectoryCsvColumns(sc).size());
  Eigen::MatrixXd table(static_cast<Eigen::Index>(r.samples.size()), cols);
  const int N = sc.team().agents();
  std::vector<RobotData> rd;
  for (const RobotModel& rm : sc.team().robots) rd.emplace_back(rm);
  for (std::size_t row = 0; row < r.samples.size(); ++row) {
    const TrajectorySample& s = r.samples[row];
    Eigen::Index c = 0;
    auto put = [&](double v) { table(static_cast<Eigen::Index>(row), c++) = v; };
    put(s.t);
    for (Eigen::Index k = 0; k < s.x_O.size(); ++k) put(s.x_O(k));
    for (Eigen::Index k = 0; k < s.v_O.size(); ++k) put(s.v_O(k));
    for (int i = 0; i < N; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const RobotModel& rm = sc.team().robots[ui];
      for (Eigen::Index k = 0; k < s.q[ui].size(); ++k) put(s.q[ui](k));
      for (Eigen::Index k = 0; k < s.qd[ui].size(); ++k) put(s.qd[ui](k));
      for (Eigen::Index k = 0; k < s.u[ui].size(); ++k) put(s.u[ui](k));
      for (Eigen::Index k = 0; k < s.e[ui].size(); ++k) put(s.e[ui](k));
      forwardKinematics(rm, rd[ui], s.q[ui]);
      for (int k = 0; k < 3; ++k) put(rd[ui].p_E(k));
      for (int k = 0; k < 3; ++k) put(rd[ui].p_link[static_cast<std::size_t>(baseLink(rm))](k));
    }
    for (double v :
         {s.obstacle_separation, s.agent_separation, s.singularity_margin, s.arm_speed_margin,
          s.obstacle_function, s.grasp_inconsistency, s.obstacle_clearance_m, s.agent_clearance_m,
          s.weld_position_m, s.weld_angle_rad})
      put(v);
    if (c != cols) throw std::logic_error("trajectoryTable: row width differs from the header");
  }
  return table;
}

void writeTrajectoryCsv(const Scenario& sc, const RunResult& r, const std::filesystem::path& path) {
  const std::vector<std::string> cols = trajectoryCsvColumns(sc);
  const Eigen::MatrixXd table = trajectoryTable(sc, r);
  AtomicFile file(path);
  std::ostream& f = file.stream();
  for (std::size_t k = 0; k < cols.size(); ++k) f << (k ? "," : "") << cols[k];
  f << "\n";
  // no-pair sentinels are written as they are: the column stays numeric. std::to_chars with 12
  // significant digits is what the stream's precision 12 prints (%.12g), without its locale
  // machinery: a row is built in `line` and written at once.
  std::string line;
  for (Eigen::Index row = 0; row < table.rows(); ++row) {
    line.clear();
    for (Eigen::Index c = 0; c < table.cols(); ++c) {
      if (c > 0) line.push_back(',');
      char buf[32];
      const std::to_chars_result res =
          std::to_chars(buf, buf + sizeof(buf), table(row, c), std::chars_format::general, 12);
      line.append(buf, res.ptr);
    }
    line.push_back('\n');
    f.write(line.data(), static_cast<std::streamsize>(line.size()));
  }
  file.commit();
}

}  // namespace cotrans
