#!/bin/sh
# The secure mode against intruders (docs/transport.md, "Secure mode"). Intruders (dds_intruder)
# join the team's domain before the team starts and stay until it has finished: each reads the
# team's three topics and publishes a forged MeasuredState with done = true (on which every
# agent that received it would end its run).
#
# Usage: dds_security.sh secure COTRANS INTRUDER OUT DOMAIN TEAM_KEYSTORE FOREIGN_KEYSTORE
#                       FOREIGN_KEYSTORE2 NX NU
#   the team runs with --security TEAM_KEYSTORE; intruders:
#     plain    no DDS Security at all                          -> receives nothing, matches no reader
#     foreign  certificates of another CA: a reader (FOREIGN_KEYSTORE's monitor enclave) and a
#              writer (FOREIGN_KEYSTORE2's plant enclave, allowed to publish the state), in two
#              processes (Cyclone applies one permissions document per process) of two CAs (so
#              that they do not match each other)
#                                                            -> receives nothing, matches no reader
#     monitor  the team's own read-only enclave cotrans/monitor -> receives samples (the control:
#              the intruder program and the test can see the team), and its writer is refused
#   and the team's run ends as a run without intruders (exit 1: a 3 s run does not converge;
#   the summary is compared with the plain run's by apps.dds_security_equals_plain).
# Usage: dds_security.sh plain COTRANS INTRUDER OUT DOMAIN NX NU
#   the control without security: the intruder reads the team and its forged state matches the
#   agents' readers; their validation drops it (done only from the plant) and counts it in
#   transport.rejected_samples, and the run ends normally (exit 0 or 1). (That a reader with access reads the team is the monitor's part above.)
set -u
MODE=$1
BIN=$2
INTRUDER=$3
OUT=$4
DOMAIN=$5
rm -rf "$OUT"
mkdir -p "$OUT"
fail=0
run_team() { # extra options...
  "$BIN" run --transport dds --solver sqp-rti --no-plots --lockstep --duration 3 --timeout 8 \
    --domain "$DOMAIN" --overwrite --out "$OUT/run" "$@" >"$OUT/run.log" 2>&1
}
if [ "$MODE" = secure ]; then
  TEAM=$6
  FOREIGN=$7
  FOREIGN2=$8
  NX=$9
  NU=${10}
  "$INTRUDER" "$DOMAIN" 120 "$NX" "$NU" - - none >"$OUT/plain.log" 2>&1 &
  P1=$!
  "$INTRUDER" "$DOMAIN" 120 "$NX" "$NU" "$FOREIGN/enclaves/cotrans/monitor" off none \
    >"$OUT/foreign.log" 2>&1 &
  P2=$!
  "$INTRUDER" "$DOMAIN" 120 "$NX" "$NU" off "$FOREIGN2/enclaves/cotrans/plant" none \
    >"$OUT/foreign_writer.log" 2>&1 &
  P4=$!
  "$INTRUDER" "$DOMAIN" 120 "$NX" "$NU" "$TEAM/enclaves/cotrans/monitor" \
    "$TEAM/enclaves/cotrans/monitor" data >"$OUT/monitor.log" 2>&1 &
  P3=$!
  sleep 1
  run_team --security "$TEAM"
  RC=$?
  sleep 1 # the intruders take what is still in flight
  kill -TERM $P1 $P2 $P3 $P4
  wait $P1; R1=$?
  wait $P2; R2=$?
  wait $P3; R3=$?
  wait $P4; R4=$?
  for f in plain foreign foreign_writer monitor; do echo "--- $f"; cat "$OUT/$f.log"; done
  echo "--- team (exit $RC)"; tail -5 "$OUT/run.log"
  [ $R1 -eq 0 ] || { echo "FAIL: the plain intruder read the team or matched its readers"; fail=1; }
  [ $R2 -eq 0 ] || { echo "FAIL: the foreign-CA intruder read the team"; fail=1; }
  [ $R4 -eq 0 ] || { echo "FAIL: the foreign-CA intruder's forged state matched a team reader"; fail=1; }
  grep -q "writer created" "$OUT/foreign_writer.log" ||
    { echo "FAIL: the foreign-CA writer was not even created (the test would prove nothing)"; fail=1; }
  [ $R3 -eq 0 ] || { echo "FAIL: the team's own monitor enclave read nothing (the control)"; fail=1; }
  grep -q "writer refused by access control" "$OUT/monitor.log" ||
    { echo "FAIL: the read-only monitor enclave could create a writer"; fail=1; }
  [ $RC -eq 1 ] || { echo "FAIL: the secure run exited $RC (1 expected: 3 s do not converge)"; fail=1; }
  grep -q '"transport": "dds"' "$OUT/run/summary.json" 2>/dev/null ||
    { echo "FAIL: no summary.json"; fail=1; }
elif [ "$MODE" = plain ]; then
  NX=$6
  NU=$7
  "$INTRUDER" "$DOMAIN" 120 "$NX" "$NU" - - reach >"$OUT/injector.log" 2>&1 &
  P2=$!
  sleep 1
  run_team
  RC=$?
  kill -TERM $P2
  wait $P2; R2=$?
  echo "--- injector"; cat "$OUT/injector.log"
  echo "--- team (exit $RC)"; tail -5 "$OUT/run.log"
  [ $R2 -eq 0 ] || { echo "FAIL: the forged state's writer matched no reader of a plain team"; fail=1; }
  # without security the forged state reaches the agents' readers and the intruder reads the
  # team; the agents' validation drops the forgery (done only from the plant) and counts it
  grep -q "received state [1-9]" "$OUT/injector.log" ||
    { echo "FAIL: the intruder read nothing of a plain team"; fail=1; }
  [ $RC -eq 1 ] || [ $RC -eq 0 ] ||
    { echo "FAIL: the plain team did not end normally (exit $RC)"; fail=1; }
  /usr/bin/python3 -c "import json,sys; t=json.load(open(sys.argv[1]))['transport']['rejected_samples']['total']; print('rejected samples', t); sys.exit(0 if t > 0 else 1)" "$OUT/run/summary.json" ||
    { echo "FAIL: the forged samples were not counted as rejected"; fail=1; }
else
  echo "usage: dds_security.sh secure|plain ..."; exit 2
fi
[ $fail -eq 0 ] && echo "PASS"
exit $fail
