#!/usr/bin/python3
"""Key frames and a video of one `cotrans run` (`cotrans render DIR`, `cotrans run --video`).

Usage: /usr/bin/python3 render_run.py DIR

Reads DIR/render_frames.csv (written by `cotrans render`: the world ellipsoids of every agent's
volumes, the object's volume and the obstacles at one frame per 0.2 s of simulated time),
DIR/trajectory.csv (the paths) and DIR/summary.json, and draws each frame as two orthographic
views, top (x-y) and side (x-z). An ellipsoid with shape matrix Sigma (centre c) projects onto a
coordinate plane as the ellipse with the 2 x 2 block of Sigma, so every body is drawn exactly as
the constraints see it. The object's path so far, the bases' paths and the goal are drawn too.

Writes into DIR/render/:
  keyframe_<k>.png   five key frames: start, 1/4, 1/2 and 3/4 of the way to convergence
                     (summary.json time_to_converge_s; the whole run if it did not converge),
                     and the last frame
  run.mp4            every frame up to 5 s after convergence, 15 frames per second (3x real
                     time), H.264 through ffmpeg
  run.gif            the same at half the resolution, 7.5 frames per second
Prints the path of every file written, one a line. Exits 3 when numpy or matplotlib are missing,
4 when ffmpeg is missing (the PNG frames are still written).
"""
import csv
import json
import os
import shutil
import subprocess
import sys

try:
    import numpy as np
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Ellipse
except ImportError as exc:
    sys.stderr.write(f"render_run.py: {exc}\n")
    sys.exit(3)

AGENT_COLOURS = ["tab:blue", "tab:green", "tab:purple", "tab:cyan", "tab:olive", "tab:brown",
                 "tab:pink", "tab:gray"]
VIEWS = [("top view (x-y)", 0, 1, "y [m]"), ("side view (x-z)", 0, 2, "z [m]")]


def ellipse(c, S, a, b, **kw):
    """The projection of the ellipsoid (c, S) onto coordinates a, b."""
    M = np.array([[S[a][a], S[a][b]], [S[b][a], S[b][b]]])
    w, V = np.linalg.eigh(M)
    w = np.sqrt(np.maximum(w, 0.0))
    ang = np.degrees(np.arctan2(V[1, 1], V[0, 1]))
    return Ellipse((c[a], c[b]), 2 * w[1], 2 * w[0], angle=ang, **kw)


def read_frames(path):
    frames = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            k = int(row["frame"])
            c = [float(row["cx"]), float(row["cy"]), float(row["cz"])]
            s00, s01, s02 = float(row["s00"]), float(row["s01"]), float(row["s02"])
            s11, s12, s22 = float(row["s11"]), float(row["s12"]), float(row["s22"])
            S = [[s00, s01, s02], [s01, s11, s12], [s02, s12, s22]]
            fr = frames.setdefault(k, {"t": float(row["t"]), "bodies": []})
            fr["bodies"].append((int(row["kind"]), int(row["agent"]), c, S))
    return [frames[k] for k in sorted(frames)]


def main():
    if len(sys.argv) != 2:
        sys.stderr.write("usage: render_run.py DIR\n")
        return 2
    d = sys.argv[1]
    frames = read_frames(os.path.join(d, "render_frames.csv"))
    traj = np.genfromtxt(os.path.join(d, "trajectory.csv"), delimiter=",", names=True)
    with open(os.path.join(d, "summary.json")) as f:
        summary = json.load(f)
    t = traj["t"]
    names = traj.dtype.names
    n_agents = sum(1 for n in names if n.startswith("pB") and n.endswith("_x"))
    goal = summary["x_O_goal"]
    # the motion: up to 5 s after the run converged (the rest is the team holding the goal)
    t_conv = summary.get("time_to_converge_s")
    if t_conv is not None:
        frames = [fr for fr in frames if fr["t"] <= t_conv + 5.0 + 1e-9]
    t_move = t_conv if t_conv is not None else frames[-1]["t"]
    out = os.path.join(d, "render")
    os.makedirs(out, exist_ok=True)

    # fixed limits over the whole run: every body at every frame, and the obstacles
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for fr in frames:
        for _, _, c, S in fr["bodies"]:
            r = np.sqrt(np.diag(np.array(S)))
            lo = np.minimum(lo, np.array(c) - r)
            hi = np.maximum(hi, np.array(c) + r)
    pad = 0.2
    lo -= pad
    hi += pad

    title = (f"{summary['scenario']}: {summary['controller']} NMPC on the {summary['plant']} "
             f"plant ({summary['solver']})")
    fig, axes = plt.subplots(2, 1, figsize=(8.0, 6.4), dpi=100)
    written = []
    frame_dir = os.path.join(out, "frames")
    os.makedirs(frame_dir, exist_ok=True)
    # key frames at 0, 1/4, 1/2, 3/4 of the motion (to convergence) and the last frame
    times = np.array([fr["t"] for fr in frames])
    key_idx = [int(np.argmin(np.abs(times - q * t_move))) for q in (0, 0.25, 0.5, 0.75)]
    key_idx = sorted(set(key_idx + [len(frames) - 1]))
    for k, fr in enumerate(frames):
        upto = t <= fr["t"] + 1e-9
        for ax, (name, a, b, ylabel) in zip(axes, VIEWS):
            ax.clear()
            ax.set_xlim(lo[a], hi[a])
            ax.set_ylim(lo[b], hi[b])
            ax.set_aspect("equal")
            ax.set_title(name, fontsize=9)
            ax.set_xlabel("x [m]", fontsize=8)
            ax.set_ylabel(ylabel, fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
            axn = "xyz"[b]
            # paths: the object's centre (agent 1's view) and every base, so far
            ax.plot(traj["x_O_x"][upto], traj["x_O_" + axn][upto], color="tab:orange", lw=1.5,
                    label="object path")
            ax.plot(traj["x_O_x"], traj["x_O_" + axn], color="tab:orange", lw=0.6, alpha=0.25)
            for i in range(n_agents):
                col = AGENT_COLOURS[i % len(AGENT_COLOURS)]
                bx, bz = f"pB{i + 1}_x", f"pB{i + 1}_{axn}"
                if bx in names and bz in names:
                    ax.plot(traj[bx][upto], traj[bz][upto], color=col, lw=0.8, ls="--")
            ax.plot([goal[0]], [goal[b] if b < len(goal) else 0.0], marker="*", color="k", ms=10,
                    ls="none", label="goal")
            for kind, agent, c, S in fr["bodies"]:
                if kind == 2:
                    ax.add_patch(ellipse(c, S, a, b, fc="tab:red", ec="darkred", alpha=0.45))
                elif kind == 1:
                    ax.add_patch(ellipse(c, S, a, b, fc="tab:orange", ec="k", alpha=0.7, lw=0.6))
                else:
                    col = AGENT_COLOURS[(agent - 1) % len(AGENT_COLOURS)]
                    ax.add_patch(ellipse(c, S, a, b, fc=col, ec="k", alpha=0.35, lw=0.4))
        axes[0].legend(loc="upper right", fontsize=7)
        fig.suptitle(f"{title}   t = {fr['t']:5.1f} s", fontsize=9)
        fig.tight_layout()
        fp = os.path.join(frame_dir, f"frame_{k:05d}.png")
        fig.savefig(fp)
        if k in key_idx:
            kp = os.path.join(out, f"keyframe_{key_idx.index(k)}.png")
            shutil.copyfile(fp, kp)
            written.append(kp)
    plt.close(fig)

    ffmpeg = shutil.which("ffmpeg")
    if ffmpeg is None:
        for w in written:
            print(w)
        sys.stderr.write("render_run.py: ffmpeg not found (apt-get install ffmpeg); no video\n")
        return 4
    pattern = os.path.join(frame_dir, "frame_%05d.png")
    mp4 = os.path.join(out, "run.mp4")
    gif = os.path.join(out, "run.gif")
    quiet = ["-hide_banner", "-loglevel", "error", "-y"]
    subprocess.run([ffmpeg, *quiet, "-framerate", "15", "-i", pattern, "-c:v", "libx264",
                    "-pix_fmt", "yuv420p", "-vf", "scale=trunc(iw/2)*2:trunc(ih/2)*2", mp4],
                   check=True)
    written.append(mp4)
    subprocess.run([ffmpeg, *quiet, "-framerate", "15", "-i", pattern, "-vf",
                    "fps=7.5,scale=400:-1:flags=lanczos,split[a][b];[a]palettegen=max_colors=64"
                    "[p];[b][p]paletteuse=dither=bayer", gif], check=True)
    written.append(gif)
    shutil.rmtree(frame_dir)
    for w in written:
        print(w)
    return 0


if __name__ == "__main__":
    sys.exit(main())
