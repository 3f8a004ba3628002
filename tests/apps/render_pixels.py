#!/usr/bin/python3
"""Checks two key frames of `cotrans render --renderer mujoco` (the first and the last) by their
pixels: each is not blank (many distinct colours, much of the frame neither the black
background nor one colour), and shows the obstacle (red), the object (orange) and agent 1's
links (blue); the object's centroid moved between the two. Exit 0 when every check holds, 1
naming each that fails.

usage: render_pixels.py FIRST.png LAST.png
Pure python (zlib, view_pixels.read_png): no imaging package needed."""
import os
import sys
from collections import Counter

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from view_pixels import read_png, report  # noqa: E402

MIN_COLOURS = 500  # distinct colours in a frame (shading, a textured floor)
MIN_DRAWN = 0.2  # fraction of pixels off the black background
MAX_ONE_COLOUR = 0.6  # fraction of pixels the most common colour may have
MIN_PX = 150  # pixels of the obstacle, of the object, of agent 1
MIN_MOVE = 10.0  # pixels between the object's centroids


def is_obstacle(p):  # red: red high, green and blue low and alike
    r, g, b = p
    return r > 90 and g < 0.45 * r and b < 0.45 * r and abs(g - b) < 0.25 * r


def is_object(p):  # orange: red high, green about half to three quarters of it, blue low
    r, g, b = p
    return r > 120 and 0.45 * r < g < 0.85 * r and b < 0.3 * r


def is_agent1(p):  # blue: blue highest, red low
    r, g, b = p
    return b > 90 and b > 1.25 * g and r < 0.5 * b


def measure(path):
    w, h, rows = read_png(path)
    colours, drawn, obj, obs, agent = Counter(), 0, [], 0, 0
    for y, row in enumerate(rows):
        for x, p in enumerate(row):
            colours[p] += 1
            if max(p) > 12:
                drawn += 1
            if is_object(p):
                obj.append((x, y))
            elif is_obstacle(p):
                obs += 1
            elif is_agent1(p):
                agent += 1
    centroid = None
    if obj:
        centroid = (sum(x for x, _ in obj) / len(obj), sum(y for _, y in obj) / len(obj))
    return {"colours": len(colours), "drawn": drawn / (w * h),
            "top": colours.most_common(1)[0][1] / (w * h), "object": len(obj),
            "centroid": centroid, "obstacle": obs, "agent": agent}


def main(argv):
    if len(argv) != 3:
        print(__doc__)
        return 2
    shots = [measure(p) for p in argv[1:]]
    failures = []
    for path, m in zip(argv[1:], shots):
        print(f"{path}: {m['colours']} colours, {100 * m['drawn']:.1f}% drawn, most common colour "
              f"{100 * m['top']:.1f}%, object {m['object']} px at {m['centroid']}, obstacle "
              f"{m['obstacle']} px, agent 1 {m['agent']} px")
        if m["colours"] < MIN_COLOURS or m["drawn"] < MIN_DRAWN or m["top"] > MAX_ONE_COLOUR:
            failures.append(f"{path}: blank ({m['colours']} colours, {100 * m['drawn']:.1f}% "
                            f"drawn, one colour on {100 * m['top']:.1f}%)")
        for what, key in (("obstacle", "obstacle"), ("object", "object"), ("agent 1", "agent")):
            if m[key] < MIN_PX:
                failures.append(f"{path}: no {what} drawn ({m[key]} px)")
    return report(shots, failures, MIN_MOVE)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
