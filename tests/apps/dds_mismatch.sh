#!/bin/sh
# One scenario for the whole team: a plant and agents started by hand on different scenarios
# (here another --duration, so another effective scenario) must refuse each other with a
# message naming both digests and exit 2, not run. Usage: dds_mismatch.sh COTRANS OUT_DIR DOMAIN
set -u
BIN=$1
OUT=$2
DOMAIN=$3
rm -rf "$OUT" "$OUT.plant.log" "$OUT.agent.log"
COMMON="--solver sqp-rti --domain $DOMAIN --timeout 60"
timeout 120 "$BIN" plant $COMMON --duration 5 --overwrite --out "$OUT" --no-plots >"$OUT.plant.log" 2>&1 &
PLANT=$!
PIDS=""
for i in 1 2 3; do
  timeout 120 "$BIN" agent --id $i $COMMON --duration 6 >>"$OUT.agent.log" 2>&1 &
  PIDS="$PIDS $!"
done
wait $PLANT
PRC=$?
FAILED=0
for p in $PIDS; do
  wait "$p"
  ARC=$?
  test "$ARC" -eq 2 || { echo "FAIL: an agent exited with $ARC, 2 expected"; FAILED=1; }
done
cat "$OUT.plant.log" "$OUT.agent.log"
test "$PRC" -eq 2 || { echo "FAIL: the plant exited with $PRC, 2 expected"; exit 1; }
test "$FAILED" -eq 0 || exit 1
grep -q "every process of a team must load the same scenario" "$OUT.plant.log" ||
  { echo "FAIL: the plant did not name the mismatch"; exit 1; }
test "$(grep -o '0x[0-9a-f]\{16\}' "$OUT.plant.log" | sort -u | wc -l)" -ge 2 ||
  { echo "FAIL: the plant's message does not name both digests"; exit 1; }
grep -q "agent .: the plant runs scenario" "$OUT.agent.log" ||
  { echo "FAIL: the agents did not name the mismatch"; exit 1; }
test ! -e "$OUT/summary.json" || { echo "FAIL: the plant ran"; exit 1; }
exit 0
