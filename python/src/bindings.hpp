// The Python module _cotrans (docs/python.md): one bind function per part of the library, each
// called once from PYBIND11_MODULE (module.cpp). The package python/cotrans wraps it.
#pragma once

#include <pybind11/pybind11.h>

#include "cotrans/model/robot.hpp"

namespace cotrans::python {

/// A task component's velocity name (the columns v_O_* of trajectory.csv).
inline const char* velocityName(TaskComponent c) {
  static const char* const k[] = {"vx", "vy", "vz", "wx", "wy", "wz"};
  return k[static_cast<int>(c)];
}
/// A task component's pose coordinate name (x-y-z Euler angles; summary.json task_components).
inline const char* poseName(TaskComponent c) {
  static const char* const k[] = {"x", "y", "z", "phi", "theta", "psi"};
  return k[static_cast<int>(c)];
}

/// ScenarioError and std::invalid_argument as ValueError (the library's message, naming the
/// field), other std::runtime_error as RuntimeError (pybind11's default).
void bindErrors(pybind11::module_& m);
/// Scenario: load_scenario, load_scenario_string, paper_scenario, the dict <-> YAML text
/// conversions and the scenario's read-only fields.
void bindScenario(pybind11::module_& m);
/// RobotModel as Robot: its fields, kinematics and dynamics; robots from URDF files.
void bindRobot(pybind11::module_& m);
/// The closed-loop run with the CLI's options, its summary JSON text and trajectory table.
void bindRun(pybind11::module_& m);

}  // namespace cotrans::python
