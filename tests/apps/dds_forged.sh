#!/bin/sh
# Issue 17: hostile input on the wire. A real-time DDS team runs the paper scenario while an
# independent participant (tests/comm/forge_samples.cpp, the idlc types through Cyclone's C API)
# joins its domain and publishes forged samples of every kind. The team must finish with its
# normal result (exit 0, converged) and the plant and every agent must have dropped and logged
# the forgeries. Usage: dds_forged.sh COTRANS FORGE_SAMPLES OUT_DIR DOMAIN
set -u
BIN=$1
FORGE=$2
OUT=$3
DOMAIN=$4
rm -rf "$OUT" "$OUT.log" "$OUT.forge.log"
"$BIN" run --transport dds --solver sqp-rti --no-plots --duration 25 --speed-margin 0.06 \
  --domain "$DOMAIN" --overwrite --out "$OUT" >"$OUT.log" 2>&1 &
RUN=$!
timeout 300 "$FORGE" "$DOMAIN" 4 120 >"$OUT.forge.log" 2>&1
FRC=$?
wait $RUN
RC=$?
cat "$OUT.forge.log"
cat "$OUT.log"
echo "forge_samples exited with $FRC, cotrans run with $RC"
test "$FRC" -eq 0 || { echo "FAIL: the forger did not publish"; exit 1; }
test "$RC" -eq 0 || { echo "FAIL: the team did not finish normally"; exit 1; }
for who in plant "agent 1" "agent 2" "agent 3"; do
  grep -q "^$who: dropped a sample on rt/cotrans/" "$OUT.log" ||
    { echo "FAIL: $who logged no dropped sample"; exit 1; }
done
for topic in prediction state status; do
  grep -q "dropped a sample on rt/cotrans/$topic" "$OUT.log" ||
    { echo "FAIL: nothing dropped on rt/cotrans/$topic"; exit 1; }
done
if grep -q "kinematic singularity\|ocp qp: NaN" "$OUT.log"; then
  echo "FAIL: a forged sample reached the solver or the plant"
  exit 1
fi
exit 0
