#include "cotrans/sim/scenario.hpp"

#include <cmath>
#include <stdexcept>

namespace cotrans {

namespace {

// the run's, the solver's and the plant's fields
void checkRunRanges(const SpecChecker& ck, const ScenarioSpec& spec) {
  ck.range("duration", spec.duration, spec.dt, kMaxDuration, "s (at least dt)");
  ck.range("plant_dt", spec.plant_dt, kMinDt * 1e-2, spec.dt, "s (at most dt)");
  const double samples = spec.duration / spec.dt;
  if (samples > kMaxSamples)
    ck.fail("duration", "duration / dt = " + SpecChecker::str(samples) +
                            " sampling instants, at most " + SpecChecker::str(kMaxSamples) +
                            " expected");
  if (spec.dt / spec.plant_dt > kMaxPlantStepsPerSample)
    ck.fail("plant_dt", "dt / plant_dt = " + SpecChecker::str(spec.dt / spec.plant_dt) +
                            " plant steps per sampling period, at most " +
                            SpecChecker::str(kMaxPlantStepsPerSample) + " expected");
  if (spec.duration / spec.plant_dt > kMaxPlantSteps)
    ck.fail("plant_dt", "duration / plant_dt = " + SpecChecker::str(spec.duration / spec.plant_dt) +
                            " plant steps, at most " + SpecChecker::str(kMaxPlantSteps) +
                            " expected");
  const NlpSolverSettings& v = spec.solver;
  if (v.max_iterations < 1 || v.max_iterations > kMaxSolverIterations)
    ck.fail("solver.max_iterations", "integer in [1, " + std::to_string(kMaxSolverIterations) +
                                         "] expected, got " + std::to_string(v.max_iterations));
  ck.range("solver.tolerance", v.tolerance, 1e-14, 1.0);
  ck.range("solver.constraint_tolerance", v.constraint_tolerance, 1e-14, 1.0);
  ck.range("solver.max_cpu_time_s", v.max_cpu_time_s, 1e-6, 3600.0, "s");
  if (v.print_level < 0 || v.print_level > 12)
    ck.fail("solver.print_level",
            "integer in [0, 12] expected (Ipopt's range), got " + std::to_string(v.print_level));

  const PlantSpec& p = spec.plant;
  ck.range("plant.mujoco_timestep", p.mujoco_timestep, kMinDt * 1e-2, 1.0, "s");
  if (p.type == "mujoco" && spec.plant_dt / p.mujoco_timestep > kMaxPlantStepsPerSample)
    ck.fail("plant.mujoco_timestep",
            "plant_dt / mujoco_timestep = " + SpecChecker::str(spec.plant_dt / p.mujoco_timestep) +
                " MuJoCo steps per plant step, at most " +
                SpecChecker::str(kMaxPlantStepsPerSample) + " expected");
  ck.range("plant.weld.solref", Eigen::VectorXd(p.weld_solref), 1e-9, 1e3);
  ck.range("plant.joint_damping", p.joint_damping, 0.0, 1e6);
  ck.range("plant.joint_friction", p.joint_friction, 0.0, 1e6);
  ck.range("plant.mismatch.mass_scale", p.mismatch.mass_scale, 1e-3, 1e3);
  ck.range("plant.mismatch.inertia_scale", p.mismatch.inertia_scale, 1e-3, 1e3);
  ck.range("plant.noise.q", p.noise_q, 0.0, 10.0);
  ck.range("plant.noise.qd", p.noise_qd, 0.0, 10.0);
  const double ratio = spec.dt / spec.plant_dt;
  if (ratio < 1.0 - 1e-9 || std::abs(ratio - std::round(ratio)) > 1e-9 * ratio)
    ck.fail("plant_dt",
            "dt = " + SpecChecker::str(spec.dt) +
                " must be a whole multiple of plant_dt = " + SpecChecker::str(spec.plant_dt));
  if (spec.duration < spec.dt) ck.fail("duration", "at least one sampling period (dt) expected");
  if (v.max_iterations < 1) ck.fail("solver.max_iterations", "at least 1 expected");
  ck.positive("solver.tolerance", v.tolerance);
  ck.positive("solver.constraint_tolerance", v.constraint_tolerance);
  ck.positive("solver.max_cpu_time_s", v.max_cpu_time_s);
}

}  // namespace

Scenario Scenario::withAgentSettings(std::vector<AgentOcpSettings> settings) const {
  if (settings.size() != agent_settings_.size())
    throw std::invalid_argument(
        "Scenario::withAgentSettings: " + std::to_string(agent_settings_.size()) +
        " agents' settings expected, got " + std::to_string(settings.size()));
  for (std::size_t i = 0; i < settings.size(); ++i) {
    const AgentOcpSettings& a = settings[i];
    const AgentOcpSettings& b = agent_settings_[i];
    if (a.u_max.size() != b.u_max.size() || a.Q.size() != b.Q.size() || a.R.size() != b.R.size() ||
        a.num_obstacles != b.num_obstacles || a.num_other_volumes != b.num_other_volumes)
      throw std::invalid_argument("Scenario::withAgentSettings: agent " + std::to_string(i) +
                                  ": dimensions or constraint counts differ from the scenario's");
  }
  Scenario s = *this;
  s.agent_settings_ = std::move(settings);
  return s;
}

Scenario buildScenario(const ScenarioSpec& spec, const std::string& source) {
  const SpecChecker ck(source);
  Scenario s;
  s.spec_ = spec;
  s.problem_ = buildTransportProblem(spec, source);
  checkControllerSpec(ck, spec.controller);
  checkControllerForTeam(ck, s.problem_, spec.controller);
  checkRunRanges(ck, spec);
  s.agent_settings_ = deriveAgentSettings(s.problem_, spec.controller);
  return s;
}

std::shared_ptr<const TeamTask> Scenario::teamTask() const {
  return std::make_shared<const TeamTask>(problem_, agent_settings_, spec_.controller);
}

}  // namespace cotrans
