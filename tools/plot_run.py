#!/usr/bin/python3
"""Figures of one `cotrans run`, like the paper's Section 5 figures.

Usage: /usr/bin/python3 plot_run.py DIR

Reads DIR/trajectory.csv and DIR/summary.json (docs/outputs.md) and writes into DIR:
  errors_agent<i>.png  error states of agent i (pose and velocity errors of its object estimate)
  object_states.png    object pose x_O(t) converging to the goal
  inputs_agent<i>.png  inputs u_i(t) with the bounds +-u_max dashed
  obstacle_function.png  the paper's c(x_O(t)) for the first obstacle, with the 0 line
  path_top.png, path_side.png  x-y and x-z views of the object, end-effector and base paths
                       with the obstacles (their shadows, ellipses) and start / goal marked
  clearance.png        signed clearances in m (ellipsoid distance) over time
  margins.png          singularity and arm-speed margins over time
Prints the path of every figure written, one a line. Needs numpy and matplotlib only; exits 3
if they cannot be imported.
"""
import json
import os
import sys

try:
    import numpy as np
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Ellipse
except ImportError as exc:  # the caller reports this and carries on
    sys.stderr.write(f"plot_run.py: {exc}\n")
    sys.exit(3)

NO_PAIR = 1e8  # RunResult's "no pair" sentinel is 1e9

UNITS = {"x": "m", "y": "m", "z": "m", "phi": "rad", "theta": "rad", "psi": "rad"}
VEL_OF = {"x": "vx", "y": "vy", "z": "vz", "phi": "wx", "theta": "wy", "psi": "wz"}
WRENCH_OF = {"x": "fx", "y": "fy", "z": "fz", "phi": "mx", "theta": "my", "psi": "mz"}
VEL_UNITS = {"vx": "m/s", "vy": "m/s", "vz": "m/s", "wx": "rad/s", "wy": "rad/s", "wz": "rad/s"}
WRENCH_UNITS = {"fx": "N", "fy": "N", "fz": "N", "mx": "N m", "my": "N m", "mz": "N m"}


def load_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, k] for k, name in enumerate(header)}


def masked(v):
    v = np.array(v, dtype=float)
    v[np.abs(v) >= NO_PAIR] = np.nan
    return v


class Figures:
    def __init__(self, out_dir):
        self.out_dir = out_dir

    def save(self, fig, name):
        path = os.path.join(self.out_dir, name)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        print(path, flush=True)


def agent_count(cols):
    n = 0
    while f"q{n + 1}_1" in cols:
        n += 1
    return n


def ellipse_patch(center, sigma, axes, **kw):
    """Shadow of the ellipsoid {x: (x-c)^T Sigma^-1 (x-c) <= 1} on the plane of `axes`."""
    s2 = sigma[np.ix_(axes, axes)]
    w, v = np.linalg.eigh(s2)
    angle = np.degrees(np.arctan2(v[1, 1], v[0, 1]))
    return Ellipse((center[axes[0]], center[axes[1]]), 2 * np.sqrt(w[1]), 2 * np.sqrt(w[0]),
                   angle=angle, **kw)


def main(argv):
    if len(argv) != 2:
        sys.stderr.write("usage: plot_run.py DIR\n")
        return 2
    out_dir = argv[1]
    cols = load_csv(os.path.join(out_dir, "trajectory.csv"))
    with open(os.path.join(out_dir, "summary.json")) as f:
        summary = json.load(f)
    figs = Figures(out_dir)
    t = cols["t"]
    comps = summary["task_components"]
    n_agents = agent_count(cols)
    title = f"{summary['scenario']} ({summary['controller']}, {summary['solver']})"
    colors = [f"C{k}" for k in range(10)]

    # error states of each agent (paper: Figs. error_ag_1..3)
    for i in range(1, n_agents + 1):
        fig, (a0, a1) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        for k, c in enumerate(comps):
            a0.plot(t, cols[f"e{i}_{c}"], color=colors[k], label=f"{c} [{UNITS[c]}]")
            v = VEL_OF[c]
            a1.plot(t, cols[f"e{i}_{v}"], color=colors[k], label=f"{v} [{VEL_UNITS[v]}]")
        a0.axhline(0.0, color="k", lw=0.6)
        a1.axhline(0.0, color="k", lw=0.6)
        a0.set_ylabel("pose error x_O - x_des")
        a1.set_ylabel("velocity v_O")
        a1.set_xlabel("time t [s]")
        a0.legend(loc="best", fontsize=8)
        a1.legend(loc="best", fontsize=8)
        a0.set_title(f"Error states of agent {i} — {title}")
        a0.grid(alpha=0.3)
        a1.grid(alpha=0.3)
        figs.save(fig, f"errors_agent{i}.png")

    # object states converging to the goal (paper: Fig. states_object)
    goal = summary["x_O_goal"]
    fig, axs = plt.subplots(len(comps), 1, figsize=(8, 1.9 * len(comps) + 1), sharex=True)
    axs = np.atleast_1d(axs)
    for k, c in enumerate(comps):
        axs[k].plot(t, cols[f"x_O_{c}"], color=colors[k], label=f"x_O {c}")
        axs[k].axhline(goal[k], color=colors[k], ls="--", lw=1.0, label="goal")
        axs[k].set_ylabel(f"{c} [{UNITS[c]}]")
        axs[k].legend(loc="best", fontsize=8)
        axs[k].grid(alpha=0.3)
    axs[-1].set_xlabel("time t [s]")
    axs[0].set_title(f"Object states and their goal — {title}")
    figs.save(fig, "object_states.png")

    # inputs with their bounds (paper: Figs. inputs of agents 1..3)
    bound = summary.get("input_bound") or []
    for i in range(1, n_agents + 1):
        fig, ax = plt.subplots(figsize=(8, 4.5))
        for k, c in enumerate(comps):
            w = WRENCH_OF[c]
            ax.plot(t, cols[f"u{i}_{w}"], color=colors[k], label=f"u_{i},{w} [{WRENCH_UNITS[w]}]")
        for b in sorted({x for x in bound if x is not None}):
            ax.axhline(b, color="k", ls="--", lw=1.0)
            ax.axhline(-b, color="k", ls="--", lw=1.0)
        if bound and bound[0] is not None:
            ax.plot([], [], color="k", ls="--", label=f"bound ±{bound[0]:g}")
        ax.set_xlabel("time t [s]")
        ax.set_ylabel("input u_i (task-space wrench)")
        ax.set_title(f"Control inputs of agent {i} — {title}")
        ax.legend(loc="best", fontsize=8)
        ax.grid(alpha=0.3)
        figs.save(fig, f"inputs_agent{i}.png")

    # the paper's obstacle function (Fig. obstacle_function)
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(t, cols["obstacle_function"], label="c(x_O(t))")
    ax.axhline(0.0, color="r", ls="--", lw=1.0, label="0 (collision above)")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("c(x_O) [m²]")
    ax.set_title(f"Obstacle function r² - |p_O - c|² (negative: clear) — {title}")
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    figs.save(fig, "obstacle_function.png")

    # paths, top (x-y) and side (x-z)
    obstacles = summary.get("obstacles", [])
    for name, axes, labels in (("path_top.png", (0, 1), ("x", "y")),
                               ("path_side.png", (0, 2), ("x", "z"))):
        fig, ax = plt.subplots(figsize=(8, 6))
        for j, o in enumerate(obstacles):
            R = np.array(o["R"], dtype=float)
            S = R @ np.diag(np.square(o["semi_axes"])) @ R.T
            ax.add_patch(ellipse_patch(np.array(o["center"]), S, list(axes), facecolor="0.6",
                                       edgecolor="k", alpha=0.6,
                                       label="obstacle" if j == 0 else None))
        a, b = labels
        ax.plot(cols[f"x_O_{a}"], cols[f"x_O_{b}"], color="k", lw=2.0, label="object p_O")
        for i in range(1, n_agents + 1):
            col = colors[i % 10]
            ax.plot(cols[f"pE{i}_{a}"], cols[f"pE{i}_{b}"], color=col, lw=1.2,
                    label=f"agent {i} end effector")
            ax.plot(cols[f"pB{i}_{a}"], cols[f"pB{i}_{b}"], color=col, lw=1.0, ls=":",
                    label=f"agent {i} base")
            ax.plot(cols[f"pB{i}_{a}"][0], cols[f"pB{i}_{b}"][0], "o", color=col, ms=4)
        ax.plot(cols[f"x_O_{a}"][0], cols[f"x_O_{b}"][0], "o", color="g", ms=9, label="start")
        if a in comps and b in comps:
            ax.plot(goal[comps.index(a)], goal[comps.index(b)], "*", color="r", ms=14,
                    label="goal")
        ax.set_xlabel(f"{a} [m]")
        ax.set_ylabel(f"{b} [m]")
        view = "top view (x-y)" if name == "path_top.png" else "side view (x-z)"
        ax.set_title(f"Paths, {view} — {title}")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(loc="best", fontsize=7)
        ax.grid(alpha=0.3)
        figs.save(fig, name)

    # clearances in metres
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(t, masked(cols["obstacle_clearance_m"]), label="min obstacle clearance")
    ax.plot(t, masked(cols["agent_clearance_m"]), label="min inter-agent clearance")
    ax.axhline(0.0, color="r", ls="--", lw=1.0, label="contact")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("signed distance [m]")
    ax.set_title(f"Clearances (ellipsoid to ellipsoid) — {title}")
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    figs.save(fig, "clearance.png")

    # other constraint margins
    fig, (a0, a1) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    a0.plot(t, masked(cols["singularity_margin"]), label="|det(J J^T)| - eps (min over agents)")
    a1.plot(t, masked(cols["arm_speed_margin"]), label="bound - |arm speed| (min over agents)")
    for a in (a0, a1):
        a.axhline(0.0, color="r", ls="--", lw=1.0)
        a.legend(loc="best", fontsize=8)
        a.grid(alpha=0.3)
    a0.set_ylabel("singularity margin")
    a1.set_ylabel("arm-speed margin [rad/s]")
    a1.set_xlabel("time t [s]")
    a0.set_title(f"Constraint margins — {title}")
    figs.save(fig, "margins.png")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
