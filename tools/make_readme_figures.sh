#!/usr/bin/env bash
# Regenerates the figures and numbers of docs/measurements.md (and README.md's GIF) from the
# default run:
#   bash tools/make_readme_figures.sh [path/to/cotrans]
# It runs `cotrans` (the paper scenario, decentralized), the centralized run, `cotrans bench` and
# the MuJoCo run with its video (`run --plant mujoco --video`) in a scratch
# directory, copies the figures docs/measurements.md shows into docs/figures/ and prints the
# summaries.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/build/release/bin/cotrans}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
"$bin"
"$bin" run --controller centralized
"$bin" bench --out "$work/out/bench"
# the paper scenario on the MuJoCo plant, with its video (README's GIF and key frame)
# (MuJoCo's renderer: README's GIF, plants.md's key frame; the matplotlib renderer: plants.md's
# earlier GIF and key frame)
"$bin" run --plant mujoco --solver sqp-rti --no-plots --video --out "$work/out/paper-mujoco"
cp -r out/paper-mujoco/render out/paper-mujoco/render-mujoco
"$bin" render out/paper-mujoco --renderer matplotlib
mkdir -p "$root/docs/figures"
for f in object_states errors_agent1 inputs_agent1 obstacle_function path_top path_side clearance; do
  cp "out/paper-decentralized/$f.png" "$root/docs/figures/$f.png"
done
cp out/paper-centralized/object_states.png "$root/docs/figures/object_states_centralized.png"
cp out/paper-decentralized/summary.json "$root/docs/figures/summary_decentralized.json"
cp out/paper-centralized/summary.json "$root/docs/figures/summary_centralized.json"
cp out/bench/bench.json "$root/docs/figures/bench.json"
cp out/paper-mujoco/render-mujoco/run.gif "$root/docs/figures/mujoco_render_run.gif"
cp out/paper-mujoco/render-mujoco/keyframe_1.png "$root/docs/figures/mujoco_render_keyframe.png"
cp out/paper-mujoco/render/run.gif "$root/docs/figures/mujoco_run.gif"
cp out/paper-mujoco/render/keyframe_1.png "$root/docs/figures/mujoco_keyframe.png"
cp out/paper-mujoco/summary.json "$root/docs/figures/summary_mujoco.json"
echo "figures and summaries copied to $root/docs/figures"
