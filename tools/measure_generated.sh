#!/bin/sh
# Runs the generated scenarios of seeds FIRST..LAST under one solver, with the margins and the
# exact follower rows set as given, and prints one line per seed: the exit code of `cotrans run`
# (0 converged with every hard constraint held, 1 not converged, 4 a hard constraint violated)
# and the convergence time. docs/generated-scenarios.md, "Measured", has what it gave.
#
#   tools/measure_generated.sh CLI OUTDIR SOLVER FIRST LAST SPEED_MARGIN POSITION_MARGIN DET_MARGIN EXACT
#
# EXACT 1: exact_follower_kinematics, bound_follower_singularity and bound_follower_inputs on (as
# generated since 2026-12-25); 0: off (scenarios/paper.yaml's).
set -eu
if [ $# -ne 9 ]; then
  echo "usage: $0 CLI OUTDIR SOLVER FIRST LAST SPEED_MARGIN POSITION_MARGIN DET_MARGIN EXACT" >&2
  exit 2
fi
cli=$1; out=$2; solver=$3; first=$4; last=$5; sm=$6; pm=$7; dm=$8; exact=$9
mkdir -p "$out"
s=$first
while [ "$s" -le "$last" ]; do
  f=$out/generated-$s.yaml
  "$cli" generate --seed "$s" > "$f"
  sed -i "s/^  speed_margin: .*/  speed_margin: $sm/; s/^  position_margin: .*/  position_margin: $pm/; s/^  det_margin: .*/  det_margin: $dm/" "$f"
  if [ "$exact" = 1 ]; then on=true; else on=false; fi
  sed -i "s/^  exact_follower_kinematics: .*/  exact_follower_kinematics: $on/; s/^  bound_follower_singularity: .*/  bound_follower_singularity: $on/; s/^  bound_follower_inputs: .*/  bound_follower_inputs: $on/" "$f"
  rc=0
  "$cli" run "$f" --solver "$solver" --no-plots --overwrite --out "$out/run-$s" > "$out/run-$s.log" 2>&1 || rc=$?
  conv=$(grep -o "converged at [0-9.]* s\|not converged" "$out/run-$s.log" | head -n 1 || true)
  echo "seed $s exit $rc ${conv:-no summary line}"
  s=$((s + 1))
done
