#!/usr/bin/python3
"""The scaling study's figure (`cotrans bench --scaling`, docs/scaling.md).

Usage: /usr/bin/python3 plot_scaling.py DIR

Reads DIR/scaling.csv and DIR/scaling.json and writes DIR/scaling.png, four panels against the
number of agents N, decentralized and centralized: (a) the per-agent solve's median in model
evaluations (the machine-independent unit), (b) the team's compute per sample, median, ms,
(c) the predictions' bytes per sample, (d) the time to converge (hollow markers: a run that
did not converge or violated a constraint, plotted at its duration). Prints the figure's path.
Needs matplotlib only; exits 3 if it cannot be imported.
"""
import csv
import json
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as exc:  # the caller reports this and carries on
    sys.stderr.write(f"plot_scaling.py: {exc}\n")
    sys.exit(3)


def number(text):
    return float(text) if text not in ("", None) else float("nan")


def main(d):
    with open(os.path.join(d, "scaling.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(d, "scaling.json")) as f:
        meta = json.load(f)
    fig, ax = plt.subplots(2, 2, figsize=(11, 8))
    panels = [
        (ax[0][0], "solve_p50_evaluations", "per-agent solve, median\n[model evaluations]", True),
        (ax[0][1], "team_compute_p50_ms", "team compute per sample, median [ms]", True),
        (ax[1][0], "prediction_bytes_per_sample", "predictions per sample [bytes]", False),
        (ax[1][1], "time_to_converge_s", "time to converge [s]", False),
    ]
    style = {"decentralized": ("o-", "tab:blue"), "centralized": ("s--", "tab:red")}
    for controller in ("decentralized", "centralized"):
        sel = [r for r in rows if r["controller"] == controller]
        if not sel:
            continue
        n = [int(r["agents"]) for r in sel]
        marker, colour = style[controller]
        for a, key, label, log in panels:
            if key == "time_to_converge_s":
                ok = [r["converged"] == "1" and r["constraints_held"] == "1" for r in sel]
                t = [number(r[key]) if good else meta["duration_s"] for r, good in zip(sel, ok)]
                a.plot(n, t, marker[1:], color=colour, label=controller)
                a.scatter([x for x, g in zip(n, ok) if g], [y for y, g in zip(t, ok) if g],
                          color=colour, marker=marker[0], zorder=3)
                a.scatter([x for x, g in zip(n, ok) if not g], [y for y, g in zip(t, ok) if not g],
                          facecolors="none", edgecolors=colour, marker=marker[0], zorder=3)
            else:
                a.plot(n, [number(r[key]) for r in sel], marker, color=colour, label=controller)
            a.set_ylabel(label)
            if log:
                a.set_yscale("log")
    for a, _, _, _ in panels:
        a.set_xlabel("agents N")
        a.grid(True, alpha=0.3)
        a.legend()
    fig.suptitle(f"cotrans scaling study, solver {meta['solver']}, {meta['duration_s']:g} s "
                 f"per run\n{meta['machine']['cpu']} ({meta['machine']['cores']} cores)")
    fig.tight_layout()
    out = os.path.join(d, "scaling.png")
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.stderr.write("usage: plot_scaling.py DIR\n")
        sys.exit(2)
    main(sys.argv[1])
