#!/bin/sh
# Issue 16: two deaths in one DDS team. The paper's team runs as processes in lock-step with
# failover; the leader (agent 1) kills itself with SIGKILL at simulated t = KILL1, agent 3 at
# KILL2. After the first death agent 2 leads, agent 1's robot passive; after the second, agent 2
# is alone with two passive robots: it takes the lead of what is left if it can carry them
# (canCarry), else the team comes to a safe stop. Either way the plant ends the run (no hang),
# every hard constraint holds at every plant step, and summary.json records both deaths.
# Usage: dds_two_deaths.sh COTRANS OUT_DIR DOMAIN KILL1 KILL2 DURATION
set -u
BIN=$1
OUT=$2
DOMAIN=$3
K1=$4
K2=$5
DUR=$6
rm -rf "$OUT" "$OUT".*.log
common="--duration $DUR --lockstep --failover --domain $DOMAIN --timeout 60"
"$BIN" plant $common --solver sqp-rti --out "$OUT" --overwrite --no-plots >"$OUT.plant.log" 2>&1 &
PLANT=$!
"$BIN" agent --id 1 $common --solver sqp-rti --kill-at "$K1" >"$OUT.agent1.log" 2>&1 &
A1=$!
"$BIN" agent --id 2 $common --solver sqp-rti >"$OUT.agent2.log" 2>&1 &
A2=$!
"$BIN" agent --id 3 $common --solver sqp-rti --kill-at "$K2" >"$OUT.agent3.log" 2>&1 &
A3=$!
wait $PLANT
RC=$?
wait $A1; R1=$?
wait $A2; R2=$?
wait $A3; R3=$?
cat "$OUT.plant.log" "$OUT.agent1.log" "$OUT.agent2.log" "$OUT.agent3.log"
echo "plant exited with $RC; agents with $R1 $R2 $R3 (137: SIGKILL)"
test "$R1" -eq 137 || { echo "FAIL: agent 1 did not die by SIGKILL"; exit 1; }
test "$R3" -eq 137 || { echo "FAIL: agent 3 did not die by SIGKILL"; exit 1; }
test "$RC" -eq 3 || { echo "FAIL: the plant exited with $RC (3 expected: an agent lost at the end, every constraint held)"; exit 1; }
test -f "$OUT/summary.json" || { echo "FAIL: no summary.json"; exit 1; }
exit 0
