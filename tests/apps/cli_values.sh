#!/bin/sh
# Command-line values are checked like file values: each bad value below exits 2 and the
# message names the option; nothing is run. Usage: cli_values.sh COTRANS WORK_DIR DT_HALF_YAML [dds]
set -u
. "$(dirname "$0")/expect_2.sh"  # expect_2 NAME-IN-MESSAGE ARGS...
BIN=$1
WORK=$2
DT_HALF=$3
MODE=${4:-}
rm -rf "$WORK"
mkdir -p "$WORK"
cd "$WORK" || exit 1
FAIL=0
if [ "$MODE" = dds ]; then
  # options that apply to another mode, refused before any process starts
  expect_2 --kill-after run --transport dds --kill-after 5 --domain 51
  expect_2 --restart-after run --transport dds --restart-after 5 --domain 51
  expect_2 --plant-dt run --transport dds --plant-dt 0.005 --domain 51
  expect_2 --video run --transport dds --video --domain 51
  expect_2 --domain run --transport dds --domain 0x10
  expect_2 --drop run --transport dds --drop nan --domain 51
  expect_2 --seed run --transport dds --seed -1 --domain 51
  # the kill fault in simulated time (failover): one kind of kill, a restart after the kill
  expect_2 --kill-at run --transport dds --kill-at 5 --domain 51
  expect_2 --kill-after run --transport dds --kill-agent 1 --kill-at 5 --kill-after 3 --domain 51
  expect_2 --restart-at run --transport dds --kill-agent 1 --restart-at 5 --domain 51
  expect_2 --restart-at run --transport dds --kill-agent 1 --kill-at 5 --restart-at 4 --domain 51
  expect_2 --stall-agent run --transport dds --kill-agent 1 --kill-at 5 --stall-agent 2 --stall-for 1 --domain 51
  [ -e out ] && { echo "FAIL: an output directory was made"; FAIL=1; }
  exit $FAIL
fi
for v in nan NaN inf -inf 0x10 1.5abc '' ' 1' 1e999 0; do
  expect_2 --duration run --duration "$v" --no-plots
done
expect_2 --speed-margin run --speed-margin nan --no-plots
expect_2 --speed-margin run --speed-margin 0x0 --no-plots
expect_2 --plant-dt run --plant-dt nan --no-plots
expect_2 --plant-dt run --plant-dt 1e-3x --no-plots
expect_2 --duration bench --duration nan
expect_2 --duration agent --id 1 --duration 0x10
expect_2 --id agent --id 1.0
expect_2 --mujoco-states check-model --mujoco-states 0x10
expect_2 --energy-seconds check-model --energy-seconds nan
expect_2 --agent mjcf --agent 2x
# a duration shorter than one sampling period would run 0 steps (dt 0.5 s here)
expect_2 --duration run "$DT_HALF" --duration 0.2 --no-plots
# DDS-only options without --transport dds are refused, not ignored
expect_2 --kill-agent run --kill-agent 2 --no-plots
expect_2 --kill-agent run --kill-agent 99 --no-plots
expect_2 --lockstep run --lockstep --no-plots
expect_2 --drop run --drop 0.1 --no-plots
expect_2 --domain run --domain 51 --no-plots
expect_2 --failover run --failover --no-plots
expect_2 --run-timeout run --run-timeout 5 --no-plots
expect_2 --delay-ms run --delay-ms 30 --no-plots
# nothing ran: no output directory was made
[ -e out ] && { echo "FAIL: an output directory was made"; ls -R out; FAIL=1; }
exit $FAIL
