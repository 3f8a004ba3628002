#include "cotrans/sim/plant_fallback.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace cotrans {

PlantFallback::PlantFallback(const Scenario& sc, int id, WorkerPool& pool)
    : sc_(sc), pool_(&pool), id_(id) {}

void PlantFallback::followPlan(int j, VecT<double>& u) const {
  const VecT<double>* planned = keeper_.inputAt(j);
  if (planned == nullptr)
    throw std::logic_error("PlantFallback::followPlan: no plan for instant j");
  // within U_i around the input applied last: a no-op along one plan (its inputs keep the rate
  // bound from each other), a clip when a newer plan (a late input's) replaces the one followed
  const AgentOcpSettings& st = sc_.settingsOf(id_);
  u = withinInputSet(*planned, u, st.u_max, st.du_max * st.dt);
}

PlantFallback::Kind PlantFallback::apply(int j, const Eigen::VectorXd& x, VecT<double>& u,
                                         bool allow_plan) {
  if (allow_plan && hasPlan(j)) {
    followPlan(j, u);
    return Kind::kPlanKeeper;
  }
  // a stop starts: the plans kept so far (and late ones made before now) assumed no stop
  if (last_stop_ != j - 1 || stopped_at_ < 0) stopped_at_ = j;
  keeper_.clear();
  if (!stop_)
    // one real-time iteration per instant, warm-started from the last: a bounded cost whatever
    // the agents' solver (the plant's own computation must fit in its period when paced)
    stop_ = std::make_unique<DecentralizedAgent>(sc_.teamTask(), id_,
                                                 makeSolver("sqp-rti", sc_.solver()), *pool_);
  DecentralizedAgent& a = *stop_;
  // its own plan aged while it was not used; the rate bound starts from the input applied
  if (last_stop_ >= 0 && j - last_stop_ > 1) a.elapse(j - last_stop_ - 1);
  last_stop_ = j;
  a.setInput(u);
  const VecT<double> pose = a.objectPose(x);
  const DecentralizedAgent::PredictionOf none = [](int) -> const Prediction* { return nullptr; };
  const AgentStepResult r = a.step(j, j * sc_.dt(), x, none, nullptr, &pose);
  u = a.u();
  return r.fallback && r.fallback_kind == FallbackKind::kBrake ? Kind::kBrake : Kind::kStop;
}

BrakeCheck::BrakeCheck(const Scenario& sc) : sc_(sc), plant_(sc.team()), td_(sc.team()) {
  cd_.reserve(sc.agents().size());
  for (const CoupledAgentModel& a : sc.agents()) cd_.emplace_back(a);
}

// A fallback's computation (only at instants with a robot without input): it allocates.
bool BrakeCheck::plansThenBrakeHold(int j, const Eigen::VectorXd& x,
                                    const std::vector<VecT<double>>& u,
                                    const std::vector<PlantFallback>& plant_side,
                                    const std::vector<char>& passive, int max_plan) {
  const TeamModel& team = sc_.team();
  const int N = team.agents();
  if (static_cast<int>(u.size()) != N || static_cast<int>(plant_side.size()) != N ||
      (!passive.empty() && static_cast<int>(passive.size()) != N))
    throw std::invalid_argument("BrakeCheck: one entry per robot expected");
  auto isPassive = [&](int i) { return !passive.empty() && passive[static_cast<std::size_t>(i)]; };
  report_ = ConstraintReport{};
  plan_instants_ = 0;
  brake_s_ = 0.0;
  plant_.reset(x);
  for (int i = 0; i < N; ++i) plant_.setPassive(i, isPassive(i));
  const int sub = static_cast<int>(std::lround(sc_.dt() / sc_.plant_dt()));
  std::vector<VecT<double>> v = u;
  bool braking = false;
  const int max_instants = plant_side.empty() ? 0
                                              : static_cast<int>(std::ceil(kMaxBrake / sc_.dt())) +
                                                    sc_.settingsOf(0).horizon;
  for (int k = 0; k <= max_instants; ++k) {
    const Eigen::VectorXd& xs = plant_.state();
    if (k >= max_plan) braking = true;
    if (!braking)
      for (int i = 0; i < N; ++i)
        if (!isPassive(i) && !plant_side[static_cast<std::size_t>(i)].hasPlan(j + k))
          braking = true;
    bool at_rest = braking;
    for (int i = 0; i < N; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      if (isPassive(i)) continue;
      const int n = team.robots[ui].nq();
      const int off = team.stateOffset(i);
      if (at_rest && xs.segment(off + n, n).cwiseAbs().maxCoeff() >= kRest) at_rest = false;
      if (!braking) {
        plant_side[ui].followPlan(j + k, v[ui]);
      } else {
        const AgentOcpSettings& st = sc_.settingsOf(i);
        CoupledAgentData& d = cd_[ui];
        computeCoupledTerms(sc_.agents()[ui], d, xs.segment(off, n), xs.segment(off + n, n));
        v[ui] = brakingInput(gravityCompensatingInput(d), d.grasp.v_O, v[ui], st.u_max,
                             st.du_max * st.dt, st.brake_gain);
      }
    }
    if (at_rest) return true;
    if (braking)
      brake_s_ += sc_.dt();
    else
      ++plan_instants_;
    for (int s = 0; s < sub; ++s) {
      try {
        plant_.step(v, sc_.plant_dt());
      } catch (const std::runtime_error&) {
        return false;  // the predicted motion cannot go on (a singular configuration)
      }
      checkHardConstraints(sc_, td_, plant_.state(), (j + k) * sc_.dt() + (s + 1) * sc_.plant_dt(),
                           report_);
      if (!report_.allHeld()) return false;
    }
  }
  return false;  // not at rest within kMaxBrake
}

bool applyPlantFallbacks(int j, const Eigen::VectorXd& x, const std::vector<char>& missing,
                         std::vector<PlantFallback>& plant_side, std::vector<VecT<double>>& u,
                         std::vector<PlantFallback::Kind>& kinds, BrakeCheck* check,
                         const std::vector<char>& passive) {
  if (missing.size() != plant_side.size() || u.size() != plant_side.size() ||
      kinds.size() != plant_side.size())
    throw std::invalid_argument("applyPlantFallbacks: one entry per robot expected");
  bool every_plan = true, any_missing = false;
  for (std::size_t i = 0; i < missing.size(); ++i) {
    if (missing[i] && !plant_side[i].hasPlan(j)) every_plan = false;
    if (missing[i]) any_missing = true;
  }
  bool refused = false;
  if (every_plan && any_missing && check != nullptr &&
      !check->plansThenBrakeHold(j, x, u, plant_side, passive)) {
    // the plans end where the brake cannot keep every constraint: stop now, unless stopping now
    // is predicted to breach one sooner than the plans are (then the plans buy time, and the
    // test runs again at the next instant)
    const auto firstBreach = [&check]() {
      const ConstraintReport& r = check->lastReport();
      double t = std::numeric_limits<double>::infinity();
      for (const ConstraintViolation& v : r.violations) t = std::min(t, v.first_t);
      return t;
    };
    const double t_plans = firstBreach();
    const bool stop_holds = check->plansThenBrakeHold(j, x, u, plant_side, passive, 0);
    refused = stop_holds || firstBreach() >= t_plans;
    every_plan = !refused;
  }
  for (std::size_t i = 0; i < missing.size(); ++i)
    if (missing[i]) kinds[i] = plant_side[i].apply(j, x, u[i], every_plan);
  return refused;
}

const char* toString(PlantFallback::Kind k) {
  switch (k) {
    case PlantFallback::Kind::kPlanKeeper:
      return "plan-keeper";
    case PlantFallback::Kind::kStop:
      return "plant-stop";
    case PlantFallback::Kind::kBrake:
      return "plant-brake";
  }
  return "?";
}

InputSource inputSourceOf(PlantFallback::Kind kind) {
  switch (kind) {
    case PlantFallback::Kind::kPlanKeeper:
      return InputSource::kPlanKeeper;
    case PlantFallback::Kind::kStop:
      return InputSource::kPlantStop;
    case PlantFallback::Kind::kBrake:
      return InputSource::kPlantBrake;
  }
  return InputSource::kPlantBrake;
}

void countPlantInput(PlantFallback::Kind kind, TransportStats& ts) {
  if (kind == PlantFallback::Kind::kPlanKeeper)
    ++ts.plan_keeper_inputs;
  else if (kind == PlantFallback::Kind::kStop)
    ++ts.plant_stops;
  else
    ++ts.plant_brakes;
}

VecT<double> passiveWrench(const Scenario& sc, RobotData& d, int i, const Eigen::VectorXd& x) {
  const RobotModel& r = sc.team().robots[static_cast<std::size_t>(i)];
  const int n = r.nq(), off = sc.team().stateOffset(i);
  computeAgentTerms(r, d, VecJ<double>(x.segment(off, n)), VecJ<double>(x.segment(off + n, n)));
  return d.g;
}

}  // namespace cotrans
