#!/usr/bin/env bash
# Regenerates docs/scaling.md's figure and table data: the whole scaling study (about 3.5 min on
# a 2-core AMD EPYC) in a scratch directory, its scaling.png, scaling.csv and scaling.json copied
# into docs/figures/.
#   bash tools/make_scaling_figure.sh [path/to/cotrans]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/build/release/bin/cotrans}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
rc=0
"$bin" bench --scaling --out "$work/scaling" || rc=$?
if [ "$rc" -ne 0 ] && [ "$rc" -ne 1 ]; then
  echo "the study exited $rc (4: a hard constraint was violated)" >&2
  exit "$rc"
fi
mkdir -p "$root/docs/figures"
for f in scaling.png scaling.csv scaling.json; do cp "$work/scaling/$f" "$root/docs/figures/$f"; done
echo "scaling figure and data copied to $root/docs/figures (exit $rc: 1 = a run did not converge)"
