// The closed-loop run of `cotrans run` (apps/cotrans/run_command.cpp) from Python: the same
// options, the same plant factory, the summary as summary.json's text and the trajectory as
// trajectory.csv's table. The GIL is released while the loop runs; Ctrl-C stops it at the next
// sampling instant (KeyboardInterrupt after the loop has ended cleanly).
#include <chrono>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "cotrans/io/files.hpp"
#include "cotrans/io/results.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/sim/closed_loop.hpp"
#include "cotrans/solver/solver_factory.hpp"
#ifdef COTRANS_PYTHON_WITH_MUJOCO
#include "cotrans/sim/mujoco_plant.hpp"
#endif

namespace py = pybind11;

namespace cotrans::python {

namespace {

/// A finished run with the scenario it ran (both immutable).
struct PyRun {
  Scenario scenario;
  RunResult result;
  std::vector<std::string> events;  ///< ClosedLoopOptions::on_event lines
};

/// The options of `cotrans run` (in process).
struct RunArgs {
  std::string controller = "decentralized";
  std::string solver = "sqp-rti";
  std::optional<std::string> plant;
  std::optional<double> duration, plant_dt, speed_margin;
  double carry_margin = 0.2;
  int kill_agent = 0;  ///< 1-based; 0: none (--kill-agent, --kill-at, --restart-at)
  double kill_at = 0.0;
  std::optional<double> restart_at;
  int stall_agent = 0;  ///< 1-based; 0: none (--stall-agent, --stall-at, --stall-for)
  double stall_at = 0.0, stall_for = 0.0, stall_factor = 1.0;
  StallFault stall() const {
    StallFault f;
    f.agent = stall_agent - 1;
    f.at_s = stall_at;
    f.for_s = stall_for;
    f.factor = stall_factor;
    return f;
  }
  KillFault kill() const {
    KillFault f;
    f.agent = kill_agent - 1;
    f.at_s = kill_at;
    if (restart_at) f.restart_at_s = *restart_at;
    return f;
  }
};

// the scenario with the run's overrides (the CLI's --duration, --speed-margin, --plant,
// --plant-dt), built and validated again: a bad value is a ValueError naming the field
Scenario withOverrides(const Scenario& sc, const RunArgs& a) {
  if (!a.duration && !a.plant_dt && !a.speed_margin && !a.plant) return sc;
  return sc.edited([&](ScenarioSpec& s) {
    if (a.duration) s.duration = *a.duration;
    if (a.plant_dt) s.plant_dt = *a.plant_dt;
    if (a.speed_margin) s.controller.speed_margin = *a.speed_margin;
    if (a.plant) s.plant.type = *a.plant;
  });
}

// the CLI's --plant values (the scenario reader checks plant.type the same way)
void checkPlant(const std::optional<std::string>& plant) {
  if (plant && *plant != "rk4" && *plant != "mujoco")
    throw py::value_error("plant: rk4 or mujoco expected, got '" + *plant + "'");
}

ControllerKind controllerKind(const std::string& c) {
  if (c == "decentralized") return ControllerKind::kDecentralized;
  if (c == "centralized") return ControllerKind::kCentralized;
  throw py::value_error("controller: decentralized or centralized expected, got '" + c + "'");
}

void checkArgs(const Scenario& sc, const RunArgs& a) {
  if (!solverAvailable(a.solver)) {
    std::string list;
    for (const std::string& s : availableSolvers()) list += (list.empty() ? "" : ", ") + s;
    throw py::value_error("solver: one of " + list + " expected, got '" + a.solver + "'");
  }
  if (a.stall_factor != 1.0)
    throw py::value_error("stall_factor: > 1 needs a paced DDS run (cotrans run --transport dds)");
  a.stall().validate(sc.numAgents());
  a.kill().validate(sc.numAgents());
  if ((a.stall().any() || a.kill().any()) && a.controller != "decentralized")
    throw py::value_error("stall and kill faults apply to the decentralized controller only");
  if (a.stall().any() && a.kill().any())
    throw py::value_error("kill_agent: not together with stall_agent");
}

std::unique_ptr<Plant> scenarioPlant(const Scenario& sc) {
#ifdef COTRANS_PYTHON_WITH_MUJOCO
  return makeScenarioPlant(sc);
#else
  return makeRk4Plant(sc);  // throws for plant.type mujoco
#endif
}

// Python's side of a run while the GIL is released: progress, Ctrl-C and an exception of the
// progress callback stop the loop at the next sampling instant. Signals reach Python's main
// thread only, so only a run there takes the GIL back to look for them, and at most every
// kSignalPeriod: a run in another thread, or beside busy Python threads, does not wait for the
// GIL at every sampling instant. All of it runs on the loop's (the caller's) thread.
struct PythonHooks {
  static constexpr std::chrono::milliseconds kSignalPeriod{50};
  py::object progress;  // None or a callable of the fraction done
  bool main_thread = false;
  std::chrono::steady_clock::time_point next_check{};
  std::optional<py::error_already_set> error;

  /// Called with the GIL held, before the run.
  explicit PythonHooks(py::object progress_callback) : progress(std::move(progress_callback)) {
    const py::object main = py::module_::import("threading").attr("main_thread")();
    main_thread = main.attr("ident").cast<unsigned long>() == PyThread_get_thread_ident();
  }
  bool stop() {
    if (error) return true;
    if (!main_thread) return false;
    const auto now = std::chrono::steady_clock::now();
    if (now < next_check) return false;
    next_check = now + kSignalPeriod;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) error.emplace();  // KeyboardInterrupt, or a handler's error
    return error.has_value();
  }
  void report(double p) {
    if (progress.is_none() || error) return;
    py::gil_scoped_acquire gil;
    try {
      progress(p);
    } catch (py::error_already_set& e) {
      error.emplace(std::move(e));
    }
  }
};

std::unique_ptr<PyRun> runScenario(const Scenario& base, const RunArgs& a,
                                   const py::object& progress) {
  checkPlant(a.plant);
  auto run = std::make_unique<PyRun>();
  run->scenario = withOverrides(base, a);
  const ControllerKind kind = controllerKind(a.controller);
  checkArgs(run->scenario, a);
  PythonHooks hooks(progress);
  ClosedLoopOptions opt;
  opt.solver = a.solver;
  opt.make_plant = scenarioPlant;
  opt.stall = a.stall();
  opt.kill = a.kill();
  opt.carry_margin = a.carry_margin;
  opt.on_event = [&run](const std::string& line) { run->events.push_back(line); };
  opt.stop = [&hooks] { return hooks.stop(); };
  opt.progress = [&hooks](double p) { hooks.report(p); };
  {
    py::gil_scoped_release nogil;
    run->result = runClosedLoop(run->scenario, kind, opt);
  }
  if (hooks.error) throw std::move(*hooks.error);
  return run;
}

std::vector<std::string> columnsOf(const PyRun& r) {
  return trajectoryCsvColumns(r.scenario);
}

void bindRunResult(py::module_& m) {
  py::class_<PyRun>(m, "RunResult", "A finished closed-loop run (cotrans::RunResult)")
      .def_property_readonly(
          "scenario", [](const PyRun& r) { return r.scenario; },
          "the scenario that ran, with the run's overrides")
      .def(
          "summary_json", [](const PyRun& r) { return summaryJson(r.scenario, r.result); },
          "the text of summary.json (io/results.hpp summaryJson)")
      .def_property_readonly("columns", &columnsOf, "the column names of trajectory.csv")
      .def(
          "trajectory_table", [](const PyRun& r) { return trajectoryTable(r.scenario, r.result); },
          "trajectory.csv's values: one row per logged sample, one column per name")
      .def_property_readonly("converged", [](const PyRun& r) { return r.result.converged; })
      .def_property_readonly("constraints_held",
                             [](const PyRun& r) { return r.result.constraints.allHeld(); })
      .def_property_readonly(
          "events", [](const PyRun& r) { return r.events; },
          "the run's events (failovers, safe stops), one line each")
      .def("write_summary_json",
           [](const PyRun& r, const std::string& p) { writeSummaryJson(r.scenario, r.result, p); })
      .def(
          "write_trajectory_csv",
          [](const PyRun& r, const std::string& p) { writeTrajectoryCsv(r.scenario, r.result, p); })
      .def("write_solves_csv",
           [](const PyRun& r, const std::string& p) { writeSolvesCsv(r.scenario, r.result, p); })
      .def("write_scenario_yaml", [](const PyRun& r, const std::string& p) {
        writeFileAtomic(p, scenarioToYaml(r.scenario));
      });
}

}  // namespace

void bindRunOptions(py::module_& m) {
  py::class_<RunArgs>(m, "RunOptions", "the options of `cotrans run` in process")
      .def(py::init<>())
      .def_readwrite("controller", &RunArgs::controller, "decentralized | centralized")
      .def_readwrite("solver", &RunArgs::solver, "one of available_solvers()")
      .def_readwrite("plant", &RunArgs::plant, "rk4 | mujoco (None: the scenario's)")
      .def_readwrite("duration", &RunArgs::duration, "simulated seconds (None: the scenario's)")
      .def_readwrite("plant_dt", &RunArgs::plant_dt)
      .def_readwrite("speed_margin", &RunArgs::speed_margin)
      .def_readwrite("carry_margin", &RunArgs::carry_margin)
      .def_readwrite("kill_agent", &RunArgs::kill_agent)
      .def_readwrite("kill_at", &RunArgs::kill_at)
      .def_readwrite("restart_at", &RunArgs::restart_at)
      .def_readwrite("stall_agent", &RunArgs::stall_agent)
      .def_readwrite("stall_at", &RunArgs::stall_at)
      .def_readwrite("stall_for", &RunArgs::stall_for)
      .def_readwrite("stall_factor", &RunArgs::stall_factor);
}

void bindRun(py::module_& m) {
  bindRunResult(m);
  bindRunOptions(m);
  m.def("available_solvers", &availableSolvers);
  m.def("run", &runScenario, py::arg("scenario"), py::arg("options") = RunArgs(),
        py::arg("progress") = py::none(),
        "runs the scenario in closed loop as `cotrans run` does (in process)");
}

}  // namespace cotrans::python
