#!/usr/bin/env bash
# Regenerates the figures and numbers shown in README.md from the default run:
#   bash tools/make_readme_figures.sh [path/to/cotrans]
# It runs `cotrans` (the paper scenario, decentralized) and `cotrans bench` in a scratch
# directory, copies the figures README.md shows into docs/figures/ and prints the summaries.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/build/release/bin/cotrans}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
"$bin"
"$bin" run --controller centralized
"$bin" bench --out "$work/out/bench"
mkdir -p "$root/docs/figures"
for f in object_states errors_agent1 inputs_agent1 obstacle_function path_top path_side clearance; do
  cp "out/paper-decentralized/$f.png" "$root/docs/figures/$f.png"
done
cp out/paper-centralized/object_states.png "$root/docs/figures/object_states_centralized.png"
cp out/paper-decentralized/summary.json "$root/docs/figures/summary_decentralized.json"
cp out/paper-centralized/summary.json "$root/docs/figures/summary_centralized.json"
cp out/bench/bench.json "$root/docs/figures/bench.json"
echo "figures and summaries copied to $root/docs/figures"
