#include "cotrans/sim/team_controllers.hpp"

#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cotrans/agent/centralized_controller.hpp"
#include "cotrans/agent/messages.hpp"
#include "cotrans/agent/team_configuration.hpp"
#include "cotrans/comm/wire_size.hpp"
#include "cotrans/common/parallel.hpp"
#include "cotrans/sim/plant_fallback.hpp"
#include "cotrans/solver/solver_factory.hpp"

namespace cotrans {

namespace {

// the transport's counts of an agent's hold step (TransportStats::agent_holds): the same rule
// the DDS plant applies to the statuses it receives
void countHold(const SolveRecord& rec, TransportStats& ts, bool& any_hold) {
  if (rec.source != InputSource::kHold) return;
  ++ts.agent_holds;
  any_hold = true;
}

// The team holds (docs/transport.md): agent a steers toward rest at the object pose every agent
// measures, with every constraint of its FHOCP, reading the higher-priority predictions at most
// max_age instants old (older ones: their agents' current states).
AgentStepResult holdStep(DecentralizedAgent& a, int j, double t, const Eigen::VectorXd& x,
                         const DecentralizedAgent::PredictionOf& prediction_of, int max_age) {
  const VecT<double> pose = a.objectPose(x);
  const DecentralizedAgent::PredictionOf young = [&](int l) -> const Prediction* {
    const Prediction* p = prediction_of(l);
    return p && j - p->sample <= max_age ? p : nullptr;
  };
  return a.step(j, t, x, young, nullptr, &pose);
}

// "t = 8.00 s: " + what
std::string at(double t, const std::string& what) {
  char line[64];
  std::snprintf(line, sizeof line, "t = %.2f s: ", t);
  return line + what;
}

}  // namespace

// The agents, the in-process channel and each fault's state between instants.
struct DecentralizedTeamController::Impl {
  const Scenario& sc;
  ClosedLoopOptions options;
  int N = 0;
  WorkerPool& pool;
  std::shared_ptr<const TeamTask> task;  // shared by the agents
  std::vector<std::unique_ptr<DecentralizedAgent>> agents;
  InProcessChannel channel;
  // the in-process channel delivers every prediction at once (Assumption 2)
  std::vector<std::optional<Prediction>> latest;
  DecentralizedAgent::PredictionOf prediction_of;
  // what the plant applies for an agent without an input (stall, kill): its kept plan, then
  // its robot's brake
  std::vector<PlantFallback> plant_side;
  std::vector<int> last_step;  // the instant each agent last stepped at
  // the stall: under it, the rules of a real-time DDS team (docs/transport.md, "Fallback
  // rules"): a higher-priority prediction older than max_prediction_age, or a robot the plant
  // braked at the last instant, holds the team; every agent follows a hold announced at this
  // instant (by a higher-priority agent) or the previous one
  std::vector<char> held_before;
  bool braked_before = false;
  std::optional<BrakeCheck> brake_check;  // whether the kept plans can be braked from
  // the kill fault and the leader failover (docs/transport.md, "Failover")
  TeamConfiguration cfg;
  std::vector<char> passive;
  std::vector<RobotData> pdata;
  bool dying = false;      // k died at an earlier instant and no configuration dropped it yet
  bool safe_stop = false;  // the rest could not carry its robot: the team holds to the end

  Impl(const Scenario& scenario, const ClosedLoopOptions& opts);
  std::unique_ptr<NlpSolver> solverOf(int i) const {
    return options.make_solver ? options.make_solver(i) : makeSolver(options.solver, sc.solver());
  }
  // the paper's scheme, exactly
  void stepPaper(int j, double t, const Eigen::VectorXd& x, std::vector<VecT<double>>& u,
                 RunResult& res);
  void stepStalled(int j, double t, const Eigen::VectorXd& x, std::vector<VecT<double>>& u,
                   RunResult& res);
  void stepWithKill(int j, double t, const Eigen::VectorXd& x, std::vector<VecT<double>>& u,
                    RunResult& res);
  // the kill fault's changes of the team at instant j, before the agents step
  void takeOverFromTheDead(const Eigen::VectorXd& x, double t, RunResult& res);
  void rejoinOrDie(double t, const Eigen::VectorXd& x, std::vector<VecT<double>>& u,
                   RunResult& res);
  void reconfigureAll(const TeamConfiguration& next, const Eigen::VectorXd& x, double t,
                      RunResult& res);
  // sends the prediction to the team and records its plan (RunResult::plans)
  void publish(const Prediction& p, RunResult& res) {
    res.plans.push_back(PlanRecord{p.sender, p.stamp, p.q_hat});
    ++res.transport.predictions_sent;
    res.transport.prediction_bytes += static_cast<long>(wireSize(p));
    channel.publish(p);
  }
  // the wrench equivalent of a passive robot's torque (its task-space gravity g_p): logged as
  // its input, and the input applied so far when it rejoins
  VecT<double> passiveWrenchOf(int i, const Eigen::VectorXd& x) {
    return passiveWrench(sc, pdata[static_cast<std::size_t>(i)], i, x);
  }
  // an agent back from a stall or a death: its plan aged meanwhile, and the plant applied
  // other inputs
  void catchUp(DecentralizedAgent& a, int i, int j, const VecT<double>& applied) {
    const auto ui = static_cast<std::size_t>(i);
    if (last_step[ui] >= 0 && j - last_step[ui] > 1) {
      a.elapse(j - last_step[ui] - 1);
      a.setInput(applied);
    }
    last_step[ui] = j;
  }
};

DecentralizedTeamController::Impl::Impl(const Scenario& scenario, const ClosedLoopOptions& opts)
    : sc(scenario),
      options(opts),
      N(scenario.team().agents()),
      pool(opts.pool != nullptr ? *opts.pool : WorkerPool::instance()) {
  const StallFault& stall = options.stall;
  stall.validate(N);
  if (stall.any() && stall.factor != 1.0)
    throw std::invalid_argument(
        "--stall-factor: slowed solves miss deadlines only in wall-clock time: it needs a paced "
        "DDS run (--transport dds --pace F)");
  if (options.max_prediction_age < 0)
    throw std::invalid_argument("max_prediction_age: non-negative instants expected");
  task = sc.teamTask();
  for (int i = 0; i < N; ++i)
    agents.push_back(std::make_unique<DecentralizedAgent>(task, i, solverOf(i), pool));
  latest.resize(static_cast<std::size_t>(N));
  prediction_of = [this](int l) -> const Prediction* {
    std::optional<Prediction>& p = latest[static_cast<std::size_t>(l)];
    p = channel.latest(l);
    return p ? &*p : nullptr;
  };
  for (int i = 0; i < N; ++i) plant_side.emplace_back(sc, i, pool);
  last_step.assign(static_cast<std::size_t>(N), -1);
  if (options.kill.any()) {
    const KillFault& kill = options.kill;
    kill.validate(N);
    if (stall.any())
      throw std::invalid_argument("--kill-agent: not together with --stall-agent in process");
    if (!(options.carry_margin >= 0.0 && options.carry_margin < 1.0))
      throw std::invalid_argument("carry_margin: a value in [0, 1) expected");
    cfg = TeamConfiguration::initial(N);
    passive.assign(static_cast<std::size_t>(N), 0);
    for (const RobotModel& r : sc.team().robots) pdata.emplace_back(r);
  } else {
    held_before.assign(static_cast<std::size_t>(N), 0);
    brake_check.emplace(sc);
  }
}

void DecentralizedTeamController::Impl::stepPaper(int j, double t, const Eigen::VectorXd& x,
                                                  std::vector<VecT<double>>& u, RunResult& res) {
  Prediction leader_plan;
  for (int i = 0; i < N; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    DecentralizedAgent& a = *agents[ui];
    if (i == 0) a.setTeamInputs(u);  // u: the inputs applied over the last interval, so far
    const AgentStepResult r = a.step(j, t, x, prediction_of, &leader_plan);
    res.agents[ui].append(solveRecord(r));
    u[ui] = a.u();
    const Prediction p = a.prediction(j, t);
    if (i == 0) leader_plan = p;
    publish(p, res);
  }
}

void DecentralizedTeamController::Impl::stepStalled(int j, double t, const Eigen::VectorXd& x,
                                                    std::vector<VecT<double>>& u, RunResult& res) {
  const StallFault& stall = options.stall;
  // the inputs applied over the last interval, before the plant's fallbacks set this one's
  agents[0]->setTeamInputs(u);
  std::vector<char> held(static_cast<std::size_t>(N), 0);
  bool any_hold = false, braked = false, plant_input = false;
  // the stalled agents' inputs are late: the plant applies their kept plans, then stops
  // their robots, for the team (applyPlantFallbacks)
  std::vector<char> stalled(static_cast<std::size_t>(N), 0);
  for (int i = 0; i < N; ++i) stalled[static_cast<std::size_t>(i)] = stall.covers(i, t) ? 1 : 0;
  std::vector<PlantFallback::Kind> kinds(static_cast<std::size_t>(N),
                                         PlantFallback::Kind::kPlanKeeper);
  if (applyPlantFallbacks(j, x, stalled, plant_side, u, kinds, &*brake_check))
    ++res.transport.kept_plans_refused;
  bool stopping_now = false;  // the plant stops a stalled agent's robot at this instant
  for (int i = 0; i < N; ++i)
    if (stalled[static_cast<std::size_t>(i)] &&
        kinds[static_cast<std::size_t>(i)] != PlantFallback::Kind::kPlanKeeper)
      stopping_now = true;
  for (int i = 0; i < N; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    TransportStats& ts = res.transport;
    if (stalled[ui]) {
      ++ts.stalled_instants;
      ++ts.input_deadlines_missed;
      res.agents[ui].append(plantRecord(inputSourceOf(kinds[ui])));
      countPlantInput(kinds[ui], ts);
      braked = braked || kinds[ui] != PlantFallback::Kind::kPlanKeeper;  // stopping
      plant_input = true;
      continue;
    }
    DecentralizedAgent& a = *agents[ui];
    catchUp(a, i, j, u[ui]);
    int stale = 0, missing = 0;
    for (int l = 0; l < i; ++l) {
      const std::optional<Prediction> p = channel.latest(l);
      if (!p || j - p->sample > options.max_prediction_age)
        ++missing;
      else if (p->sample < j)
        ++stale;
    }
    ts.stale_predictions += stale;
    ts.missing_predictions += missing;
    bool follow = false;
    for (int l = 0; l < N; ++l)
      if (l != i && (held_before[static_cast<std::size_t>(l)] ||
                     (l < i && held[static_cast<std::size_t>(l)])))
        follow = true;
    const bool own_hold = missing > 0 || braked_before || stopping_now;
    const std::optional<Prediction> leader = channel.latest(0);
    if (own_hold || follow || (i > 0 && !leader)) {
      const AgentStepResult r = holdStep(a, j, t, x, prediction_of, options.max_prediction_age);
      const SolveRecord rec = solveRecord(r, /*hold=*/true);
      res.agents[ui].append(rec);
      countHold(rec, ts, any_hold);
      held[ui] = own_hold ? 1 : 0;
    } else {
      const AgentStepResult r = a.step(j, t, x, prediction_of, leader ? &*leader : nullptr);
      res.agents[ui].append(solveRecord(r));
    }
    u[ui] = a.u();
    publish(a.prediction(j, t), res);
    plant_side[ui].keep(j, a.plannedInputs());
  }
  if (any_hold || plant_input) ++res.transport.team_hold_samples;
  held_before = held;
  braked_before = braked;
}

void DecentralizedTeamController::Impl::reconfigureAll(const TeamConfiguration& next,
                                                       const Eigen::VectorXd& x, double t,
                                                       RunResult& res) {
  cfg = next;
  for (const int i : cfg.live)
    agents[static_cast<std::size_t>(i)]->reconfigure(cfg, solverOf(i), x);
  for (int i = 0; i < N; ++i) passive[static_cast<std::size_t>(i)] = cfg.isPassive(i) ? 1 : 0;
  res.transport.epoch = cfg.epoch;
  res.transport.configurations.emplace_back(t, cfg.describe());
  if (options.on_event) options.on_event(at(t, "team configuration " + cfg.describe()));
}

void DecentralizedTeamController::Impl::takeOverFromTheDead(const Eigen::VectorXd& x, double t,
                                                            RunResult& res) {
  // the next sampling instant after the death: the successor takes over (in process the
  // missing input is seen at once; over DDS the liveliness or the predictions' age)
  TransportStats& ts = res.transport;
  const int k = options.kill.agent;
  const TeamConfiguration next = cfg.without(k);
  std::string why;
  if (canCarry(*task, next, x, options.carry_margin, &why)) {
    dying = false;
    ++ts.failovers;
    ts.failover_times_s.push_back(t);
    reconfigureAll(next, x, t, res);
    return;
  }
  safe_stop = true;
  ts.safe_stop = true;
  ts.safe_stop_time_s = t;
  ts.safe_stop_reason = why;
  if (options.on_event)
    options.on_event(at(t, "safe stop: the live agents cannot carry agent " +
                               std::to_string(k + 1) + "'s robot: " + why));
}

void DecentralizedTeamController::Impl::rejoinOrDie(double t, const Eigen::VectorXd& x,
                                                    std::vector<VecT<double>>& u, RunResult& res) {
  TransportStats& ts = res.transport;
  const KillFault& kill = options.kill;
  const int k = kill.agent;
  const auto uk = static_cast<std::size_t>(k);
  if (!kill.dead(k, t) && cfg.isPassive(k)) {
    // restarted: rejoins as the lowest-priority follower, from what its drives applied
    ++ts.rejoins;
    ++ts.agent_restarts;
    ts.rejoin_times_s.push_back(t);
    agents[uk]->setInput(passiveWrenchOf(k, x));
    u[uk] = agents[uk]->u();
    reconfigureAll(cfg.rejoined(k), x, t, res);
  } else if (!kill.dead(k, t) && dying) {
    // restarted before any takeover (the safe stop): back in its old place
    dying = false;
  }
  if (kill.dead(k, t) && cfg.isLive(k) && !dying) {
    dying = true;
    ++ts.agent_kills;
  }
}

void DecentralizedTeamController::Impl::stepWithKill(int j, double t, const Eigen::VectorXd& x,
                                                     std::vector<VecT<double>>& u, RunResult& res) {
  TransportStats& ts = res.transport;
  const int k = options.kill.agent;
  const std::vector<VecT<double>> u_before = u;  // the inputs applied over the last interval
  if (j == 0) ts.configurations.emplace_back(0.0, cfg.describe());
  if (dying && !safe_stop) takeOverFromTheDead(x, t, res);
  rejoinOrDie(t, x, u, res);
  for (int i = 0; i < N; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (cfg.isPassive(i)) {
      u[ui] = passiveWrenchOf(i, x);
      ++ts.passive_instants;
      res.agents[ui].append(plantRecord(InputSource::kPassive));
    } else if (i == k && dying) {
      // no input of the dead agent: the plant's fallback runs its robot
      ++ts.input_deadlines_missed;
      const PlantFallback::Kind kind = plant_side[ui].apply(j, x, u[ui]);
      res.agents[ui].append(plantRecord(inputSourceOf(kind)));
      countPlantInput(kind, ts);
    }
  }
  bool any_hold = false;
  for (const int i : cfg.live) {
    const auto ui = static_cast<std::size_t>(i);
    if (i == k && dying) continue;
    DecentralizedAgent& a = *agents[ui];
    catchUp(a, i, j, u[ui]);
    if (safe_stop) {
      const AgentStepResult r = holdStep(a, j, t, x, prediction_of, options.max_prediction_age);
      const SolveRecord rec = solveRecord(r, /*hold=*/true);
      res.agents[ui].append(rec);
      countHold(rec, ts, any_hold);
    } else {
      // a dying leader's followers read its last plan shifted until the takeover
      const std::optional<Prediction> leader = channel.latest(cfg.leader());
      if (a.isLeader()) a.setTeamInputs(u_before);
      const AgentStepResult r = a.step(j, t, x, prediction_of, leader ? &*leader : nullptr);
      res.agents[ui].append(solveRecord(r));
    }
    u[ui] = a.u();
    publish(a.prediction(j, t), res);
    plant_side[ui].keep(j, a.plannedInputs());
  }
  if (any_hold || dying) ++ts.team_hold_samples;
}

DecentralizedTeamController::DecentralizedTeamController(const Scenario& scenario,
                                                         const ClosedLoopOptions& options)
    : impl_(std::make_unique<Impl>(scenario, options)) {}

DecentralizedTeamController::~DecentralizedTeamController() = default;

RunResult DecentralizedTeamController::initialResult() const {
  const Impl& m = *impl_;
  RunResult init;
  init.controller = "decentralized";
  init.solver = m.options.solver;
  init.agents.resize(static_cast<std::size_t>(m.N));
  for (int i = 0; i < m.N; ++i)
    init.agents[static_cast<std::size_t>(i)].role = i == 0 ? "leader" : "follower";
  init.transport.stall = m.options.stall;
  if (m.options.kill.any()) init.transport.kill = m.options.kill;
  return init;
}

void DecentralizedTeamController::computeInputs(int j, double t, const Eigen::VectorXd& x,
                                                std::vector<VecT<double>>& u, RunResult& res) {
  Impl& m = *impl_;
  if (m.options.kill.any())
    m.stepWithKill(j, t, x, u, res);
  else if (m.options.stall.any())
    m.stepStalled(j, t, x, u, res);
  else
    m.stepPaper(j, t, x, u, res);
}

const std::vector<char>* DecentralizedTeamController::passive() const {
  return impl_->options.kill.any() ? &impl_->passive : nullptr;
}

const DecentralizedAgent& DecentralizedTeamController::agent(int i) const {
  return *impl_->agents.at(static_cast<std::size_t>(i));
}

struct CentralizedTeamController::Impl {
  const Scenario& sc;
  std::string solver;
  CentralizedController ctrl;
  Impl(const Scenario& scenario, const ClosedLoopOptions& options)
      : sc(scenario),
        solver(options.solver),
        ctrl(scenario.team(), scenario.agents(), scenario.settingsOf(0),
             options.make_solver ? options.make_solver(0)
                                 : makeSolver(options.solver, scenario.solver()),
             scenario.agentSettings()) {}
};

namespace {

// the centralized controller's own checks, before it is built
const Scenario& centralizedScenario(const Scenario& sc, const ClosedLoopOptions& options) {
  if (sc.spec().controller.disturbance_gain > 0.0)
    throw std::invalid_argument(
        "controller.disturbance_gain: offset-free control is built for the decentralized "
        "controller only");
  if (options.stall.any())
    throw std::invalid_argument(
        "--stall-agent: the stall fault applies to the decentralized "
        "controller's agents only");
  return sc;
}

}  // namespace

CentralizedTeamController::CentralizedTeamController(const Scenario& scenario,
                                                     const ClosedLoopOptions& options)
    : impl_(std::make_unique<Impl>(centralizedScenario(scenario, options), options)) {
  const Scenario& sc = impl_->sc;
  const TeamModel& team = sc.team();
  CentralizedOcp& ocp = impl_->ctrl.ocp();
  if (sc.settingsOf(0).lqr_terminal_weight) {
    std::vector<VecJ<double>> qg;
    for (int i = 0; i < team.agents(); ++i) qg.push_back(goalConfiguration(sc.problem(), i));
    const Eigen::VectorXd Xg = teamState(team, qg);
    ocp.input().X0 = Xg;
    ocp.updateInputReference();
    ocp.setTerminalWeight(centralizedLqrTerminalWeight(ocp, Xg, ocp.input().U_ref));
  }
}

CentralizedTeamController::~CentralizedTeamController() = default;

RunResult CentralizedTeamController::initialResult() const {
  RunResult init;
  init.controller = "centralized";
  init.solver = impl_->solver;
  init.agents.resize(1);
  init.agents[0].role = "team";
  return init;
}

void CentralizedTeamController::computeInputs(int /*j*/, double t, const Eigen::VectorXd& x,
                                              std::vector<VecT<double>>& u, RunResult& res) {
  const Scenario& sc = impl_->sc;
  const int N = sc.team().agents();
  const int m = sc.team().m();
  CentralizedOcpInput& in = impl_->ctrl.ocp().input();
  in.X0 = x;
  in.U_prev.resize(N * m);
  for (int i = 0; i < N; ++i) in.U_prev.segment(i * m, m) = u[static_cast<std::size_t>(i)];
  in.x_des = sc.x_des();
  in.obstacles = sc.obstacles();
  const CentralizedStepResult r = impl_->ctrl.step();
  res.agents[0].append(solveRecord(r));
  for (int i = 0; i < N; ++i) u[static_cast<std::size_t>(i)] = r.U.segment(i * m, m);
  for (int i = 0; i < N; ++i) {
    PlanRecord plan{i, t, {}};
    for (int k = 0; k <= sc.settingsOf(0).horizon; ++k)
      plan.q.push_back(impl_->ctrl.plannedConfiguration(i, k));
    res.plans.push_back(std::move(plan));
  }
}

std::unique_ptr<TeamController> makeTeamController(const Scenario& scenario, ControllerKind kind,
                                                   const ClosedLoopOptions& options) {
  if (kind == ControllerKind::kCentralized)
    return std::make_unique<CentralizedTeamController>(scenario, options);
  return std::make_unique<DecentralizedTeamController>(scenario, options);
}

RunResult runDecentralized(const Scenario& sc, const ClosedLoopOptions& options) {
  DecentralizedTeamController controller(sc, options);
  return simulateClosedLoop(sc, options, controller);
}

RunResult runCentralized(const Scenario& sc, const ClosedLoopOptions& options) {
  CentralizedTeamController controller(sc, options);
  return simulateClosedLoop(sc, options, controller);
}

RunResult runClosedLoop(const Scenario& scenario, ControllerKind kind,
                        const ClosedLoopOptions& options) {
  const std::unique_ptr<TeamController> controller = makeTeamController(scenario, kind, options);
  return simulateClosedLoop(scenario, options, *controller);
}

}  // namespace cotrans
