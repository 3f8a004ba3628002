#include "cotrans/agent/run_stats.hpp"

#include <algorithm>
#include <array>

namespace cotrans {

namespace {
constexpr std::array kSources = {
    InputSource::kSolve,     InputSource::kRecovery,   InputSource::kShiftedPlan,
    InputSource::kBrake,     InputSource::kHold,       InputSource::kPlanKeeper,
    InputSource::kPlantStop, InputSource::kPlantBrake, InputSource::kPassive};
}  // namespace

const char* toString(InputSource s) {
  switch (s) {
    case InputSource::kSolve:
      return "none";
    case InputSource::kRecovery:
      return "recovery";
    case InputSource::kShiftedPlan:
      return "shifted-plan";
    case InputSource::kBrake:
      return "brake";
    case InputSource::kHold:
      return "hold";
    case InputSource::kPlanKeeper:
      return "plan-keeper";
    case InputSource::kPlantStop:
      return "plant-stop";
    case InputSource::kPlantBrake:
      return "plant-brake";
    case InputSource::kPassive:
      return "passive";
  }
  return "?";
}

std::optional<InputSource> inputSourceFromString(std::string_view text) {
  for (InputSource s : kSources)
    if (text == toString(s)) return s;
  return std::nullopt;
}

InputSource inputSourceOf(FallbackKind k) {
  switch (k) {
    case FallbackKind::kNone:
      return InputSource::kSolve;
    case FallbackKind::kShiftedPlan:
      return InputSource::kShiftedPlan;
    case FallbackKind::kBrake:
      return InputSource::kBrake;
    case FallbackKind::kRecovery:
      return InputSource::kRecovery;
  }
  return InputSource::kSolve;
}

SolveRecord solveRecord(const AgentStepResult& r, bool hold) {
  SolveRecord s;
  s.solve_ms = 1e3 * r.solve.solve_time_s;
  s.preparation_ms = 1e3 * r.solve.preparation_time_s;
  s.feedback_ms = 1e3 * r.solve.feedback_time_s;
  s.prefetch_ms = 1e3 * r.prefetch_time_s;
  s.iterations = r.solve.iterations;
  s.status = r.solve.status;
  s.source = r.fallback ? inputSourceOf(r.fallback_kind)
             : hold     ? InputSource::kHold
                        : InputSource::kSolve;
  s.tracking_residual = r.tracking_residual;
  s.leader_plan_infeasible = r.leader_plan_infeasible;
  return s;
}

SolveRecord solveRecord(const CentralizedStepResult& r) {
  SolveRecord s;
  s.solve_ms = 1e3 * r.solve.solve_time_s;
  s.preparation_ms = 1e3 * r.solve.preparation_time_s;
  s.feedback_ms = 1e3 * r.solve.feedback_time_s;
  s.iterations = r.solve.iterations;
  s.status = r.solve.status;
  s.source = r.fallback ? inputSourceOf(r.fallback_kind) : InputSource::kSolve;
  return s;
}

SolveRecord plantRecord(InputSource s) {
  SolveRecord r;
  r.prefetch_ms = 0.0;  // (in process: nothing was prepared)
  r.source = s;
  return r;
}

void writeRecord(const SolveRecord& r, AgentStatus& s) {
  s.solve_ms = r.solve_ms;
  s.preparation_ms = r.preparation_ms;
  s.feedback_ms = r.feedback_ms;
  s.iterations = r.iterations;
  s.solver_status = r.status ? toString(*r.status) : "";
  s.fallback = toString(r.source);
  s.tracking_residual = r.tracking_residual;
  s.infeasible = r.status == SolveStatus::kInfeasible;
  s.leader_plan_infeasible = r.leader_plan_infeasible;
}

SolveRecord recordOf(const AgentStatus& s) {
  SolveRecord r;
  r.solve_ms = s.solve_ms;
  r.preparation_ms = s.preparation_ms;
  r.feedback_ms = s.feedback_ms;
  r.iterations = s.iterations;
  r.status = solveStatusFromString(s.solver_status);
  r.source = inputSourceFromString(s.fallback).value_or(InputSource::kSolve);
  r.tracking_residual = s.tracking_residual;
  r.leader_plan_infeasible = s.leader_plan_infeasible;
  return r;
}

void AgentRunStats::append(const SolveRecord& r) {
  if (r.prefetch_ms && prefetch_ms.size() == solve_ms.size()) prefetch_ms.push_back(*r.prefetch_ms);
  solve_ms.push_back(r.solve_ms);
  preparation_ms.push_back(r.preparation_ms);
  feedback_ms.push_back(r.feedback_ms);
  iterations.push_back(r.iterations);
  if (r.status == SolveStatus::kInfeasible) ++infeasible;
  if (isFallback(r.source)) {
    ++failures;
    ++fallbacks;
    if (r.source == InputSource::kBrake) ++brakes;
    if (r.source == InputSource::kRecovery) ++recoveries;
  }
  if (r.leader_plan_infeasible) ++infeasible_leader_plans;
  status.push_back(r.status);
  source.push_back(r.source);
  max_tracking_residual = std::max(max_tracking_residual, r.tracking_residual);
  tracking_residual.push_back(r.tracking_residual);
}

const char* AgentRunStats::statusName(std::size_t k) const {
  if (k < status.size() && status[k]) return toString(*status[k]);
  return k < source.size() && source[k] == InputSource::kPassive ? "passive" : "no-input";
}

}  // namespace cotrans
