"""cotrans: decentralized cooperative object transportation with NMPC, from Python.

The C++ library (the compiled module ``cotrans._cotrans``) does the work; this package gives it
a Python face (docs/python.md):

- scenarios: ``load_scenario(path)``, ``scenario_from_dict(d)``, ``paper_scenario()``; a bad
  field is a ``ValueError`` with the library's message naming the field;
- runs: ``run(scenario, controller=..., solver=..., plant=..., duration=...)``, the options of
  ``cotrans run``; the result's ``summary`` is summary.json as a dict, its ``trajectory`` the
  columns of trajectory.csv as numpy arrays;
- models: ``Robot`` (``scenario.robots``, ``robot_from_urdf``) with forward kinematics,
  Jacobians, the mass matrix and the dynamics terms of an agent.
"""
import json
import os
import sys

_HINT = (" (cotrans is built for Debian's /usr/bin/python3 with python3-numpy; this is "
         + sys.executable + ", Python " + sys.version.split()[0] + ": docs/python.md)")
try:
    import numpy as np  # noqa: F401  (the module's arrays are numpy arrays)
    from . import _cotrans
except ImportError as e:
    raise ImportError(str(e) + _HINT) from e

from ._cotrans import (  # noqa: F401  (re-exported)
    Robot,
    RunOptions,
    Scenario,
    ScenarioError,
    available_solvers,
    dict_to_yaml,
    load_scenario_string,
    paper_scenario,
    paper_scenario_yaml,
    robot_from_urdf,
    scaling_scenario,
    yaml_to_dict,
)

__version__ = _cotrans.__version__

__all__ = [
    "Robot", "Run", "RunOptions", "Scenario", "ScenarioError", "Trajectory",
    "available_solvers", "dict_to_yaml", "load_scenario", "load_scenario_string",
    "paper_scenario", "paper_scenario_yaml", "robot_from_urdf", "run", "scaling_scenario",
    "scenario_from_dict", "yaml_to_dict",
]

# the per-sample margins of trajectory.csv (docs/outputs.md)
MARGIN_COLUMNS = (
    "obstacle_separation", "agent_separation", "singularity_margin", "arm_speed_margin",
    "obstacle_function", "grasp_inconsistency", "obstacle_clearance_m", "agent_clearance_m",
    "weld_position_m", "weld_angle_rad",
)


def load_scenario(path):
    """Reads and builds a scenario file (relative URDF paths: from the file's folder).

    FileNotFoundError when there is no such file; ValueError naming the file, line and field
    when the scenario is invalid.
    """
    path = os.fspath(path)
    if not os.path.exists(path):
        raise FileNotFoundError(2, "no such scenario file", path)
    return _cotrans.load_scenario(path)


def _resolve_urdf_files(d, base_dir):
    agents = d.get("agents")
    if not isinstance(agents, list):
        return
    for agent in agents:
        robot = agent.get("robot") if isinstance(agent, dict) else None
        if isinstance(robot, dict) and robot.get("type") == "urdf":
            f = robot.get("file")
            if isinstance(f, str) and not os.path.isabs(f):
                robot["file"] = os.path.join(os.fspath(base_dir), f)


def scenario_from_dict(d, base_dir=None, source="<dict>"):
    """Builds a scenario from a dict of the scenario file's fields (docs/scenario-format.md).

    The dict becomes YAML text (``dict_to_yaml(d)``) that the library's own reader validates,
    so the checks and messages are those of a file: ``ValueError("<dict>:12: agents[1].grasp
    .p_EO: 3 numbers expected, got 2")`` (the line is the YAML text's). Numbers may be floats,
    ints, numpy arrays or expressions as strings ("pi/4"). ``base_dir``: the folder relative
    URDF files are read from (default: the working directory). ``Scenario.to_dict()`` gives a
    dict to edit.
    """
    if not isinstance(d, dict):
        raise TypeError("scenario_from_dict: a dict expected, got " + type(d).__name__)
    if base_dir is not None:
        d = json.loads(json.dumps(d, default=_jsonable))  # a deep copy to edit
        _resolve_urdf_files(d, base_dir)
    return _cotrans.load_scenario_string(dict_to_yaml(d), source)


def _jsonable(v):
    if hasattr(v, "tolist"):
        return v.tolist()
    raise TypeError(type(v).__name__ + " is not a scenario value")


class Trajectory:
    """trajectory.csv of a run as numpy arrays (one row per logged sample).

    ``t`` (n,), ``x_O`` and ``v_O`` (n, m), per agent i (0-based lists) ``q[i]``, ``qd[i]``
    (n, nq_i), ``u[i]`` (n, m), ``e[i]`` (n, 2m), ``p_E[i]`` and ``p_B[i]`` (n, 3), the margins
    as ``margins[name]`` (n,); ``table`` and ``columns`` are the whole CSV.
    """

    def __init__(self, table, columns, scenario):
        self.table = table
        self.columns = list(columns)
        self._index = {c: k for k, c in enumerate(self.columns)}
        m = len(scenario.task_components)
        self.t = self.column("t")
        self.x_O = table[:, 1:1 + m]
        self.v_O = table[:, 1 + m:1 + 2 * m]
        self.q, self.qd, self.u, self.e, self.p_E, self.p_B = [], [], [], [], [], []
        for i, robot in enumerate(scenario.robots):
            a = str(i + 1)
            self.q.append(self._block("q" + a + "_1", robot.nq))
            self.qd.append(self._block("qd" + a + "_1", robot.nq))
            self.u.append(self._block(self.columns[self._index["qd" + a + "_1"] + robot.nq], m))
            self.e.append(self._block(self.columns[self._index["qd" + a + "_1"] + robot.nq + m],
                                      2 * m))
            self.p_E.append(self._block("pE" + a + "_x", 3))
            self.p_B.append(self._block("pB" + a + "_x", 3))
        self.margins = {name: self.column(name) for name in MARGIN_COLUMNS}

    def _block(self, first, width):
        k = self._index[first]
        return self.table[:, k:k + width]

    def column(self, name):
        """The column of trajectory.csv named ``name`` (KeyError naming it when there is none)."""
        if name not in self._index:
            raise KeyError("trajectory has no column '" + name + "'")
        return self.table[:, self._index[name]]

    def __len__(self):
        return self.table.shape[0]


class Run:
    """A finished closed-loop run: ``summary`` (summary.json as a dict), ``trajectory``."""

    def __init__(self, result):
        self._result = result
        self._summary = None
        self._trajectory = None

    @property
    def scenario(self):
        """The scenario that ran, with the run's overrides (duration, plant, ...)."""
        return self._result.scenario

    @property
    def summary(self):
        """summary.json as a dict: exactly what `cotrans run` writes (docs/outputs.md)."""
        if self._summary is None:
            self._summary = json.loads(self._result.summary_json())
        return self._summary

    @property
    def trajectory(self):
        if self._trajectory is None:
            self._trajectory = Trajectory(self._result.trajectory_table(), self._result.columns,
                                          self.scenario)
        return self._trajectory

    @property
    def converged(self):
        return self._result.converged

    @property
    def constraints_held(self):
        """Every hard constraint held at every plant step against its true bound."""
        return self._result.constraints_held

    @property
    def exit_code(self):
        """What `cotrans run` exits with: 4 a constraint violated, else 0 converged or 1."""
        if not self.constraints_held:
            return 4
        return 0 if self.converged else 1

    @property
    def events(self):
        return self._result.events

    def write(self, directory):
        """Writes summary.json, trajectory.csv, solves.csv and scenario.yaml into directory."""
        directory = os.fspath(directory)
        os.makedirs(directory, exist_ok=True)
        self._result.write_summary_json(os.path.join(directory, "summary.json"))
        self._result.write_trajectory_csv(os.path.join(directory, "trajectory.csv"))
        self._result.write_solves_csv(os.path.join(directory, "solves.csv"))
        self._result.write_scenario_yaml(os.path.join(directory, "scenario.yaml"))
        return directory

    def __repr__(self):
        return "<cotrans.Run %s %s: converged %s, constraints held %s>" % (
            self.summary["controller"], self.summary["solver"], self.converged,
            self.constraints_held)


def run(scenario, controller="decentralized", solver="sqp-rti", plant=None, duration=None,
        plant_dt=None, speed_margin=None, carry_margin=0.2, kill_agent=0, kill_at=0.0,
        restart_at=None, stall_agent=0, stall_at=0.0, stall_for=0.0, progress=None):
    """Runs the scenario in closed loop in this process, as `cotrans run` does.

    controller: "decentralized" (the paper's) or "centralized"; solver: one of
    ``available_solvers()`` ("ipopt", "sqp", "sqp-rti"); plant: "rk4" or "mujoco" (None: the
    scenario's); duration, plant_dt, speed_margin: overrides of the scenario's (None: keep);
    kill_agent (1-based) at kill_at [s], restart_at; stall_agent from stall_at for stall_for [s];
    progress: a callable of the fraction done, called after every sampling instant. The GIL is
    released while the loop runs; Ctrl-C stops it (KeyboardInterrupt). Returns a ``Run``.
    """
    if isinstance(scenario, dict):
        scenario = scenario_from_dict(scenario)
    o = RunOptions()
    o.controller, o.solver, o.plant = controller, solver, plant
    o.duration, o.plant_dt, o.speed_margin = duration, plant_dt, speed_margin
    o.carry_margin = carry_margin
    o.kill_agent, o.kill_at, o.restart_at = kill_agent, kill_at, restart_at
    o.stall_agent, o.stall_at, o.stall_for = stall_agent, stall_at, stall_for
    if progress is not None and not callable(progress):
        raise TypeError("progress: a callable expected")
    return Run(_cotrans.run(scenario, o, progress))
