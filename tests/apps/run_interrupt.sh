#!/bin/sh
# SIGINT or SIGTERM to an in-process `cotrans run`: it stops at the next sampling instant,
# writes the outputs of what ran with "interrupted": true in summary.json, and exits 128 + the
# signal (130 / 143). The run is far longer than the test: whenever the signal comes (while the
# solvers are set up or mid-run), the summary must say the run was cut short.
# Usage: run_interrupt.sh COTRANS OUT_DIR INT|TERM
set -u
BIN=$1
OUT=$2
SIG=$3
rm -rf "$OUT"
"$BIN" run --duration 5000 --solver sqp-rti --no-plots --out "$OUT" &
RUN=$!
sleep 2
kill -"$SIG" "$RUN"
T=0
while kill -0 "$RUN" 2>/dev/null; do
  sleep 0.1
  T=$((T + 1))
  if [ $T -gt 600 ]; then echo "run still alive 60 s after SIG$SIG"; kill -9 "$RUN"; exit 1; fi
done
wait "$RUN"
RC=$?
echo "run exited with $RC"
if [ "$SIG" = INT ]; then WANT=130; else WANT=143; fi
[ $RC -eq $WANT ] || { echo "exit $WANT expected"; exit 1; }
S="$OUT/summary.json"
[ -s "$S" ] || { echo "no $S"; exit 1; }
grep -q '"interrupted": true' "$S" || { echo "not marked interrupted"; cat "$S"; exit 1; }
grep -q "\"interrupted_by\": \"SIG$SIG\"" "$S" || { echo "signal not recorded"; exit 1; }
grep -q '"converged": false' "$S" || { echo "an interrupted run counted as converged"; exit 1; }
[ -s "$OUT/trajectory.csv" ] || { echo "no trajectory.csv"; exit 1; }
# no temporary file of an atomic write left behind
if ls -a "$OUT" | grep -q '\.tmp-'; then echo "temporary files left"; ls -a "$OUT"; exit 1; fi
echo "interrupted run written: $(grep '"steps"' "$S")"
