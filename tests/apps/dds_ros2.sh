#!/bin/sh
# ROS 2 out of the box (docs/transport.md): tests/ros2/ros2_node.c, a stand-in for a stock ROS 2
# node (its own types from the .msg files, ROS 2's default QoS, configured only through
# CYCLONEDDS_URI = the shipped config/cyclonedds-ros2.xml), on the team's domain.
# Usage: dds_ros2.sh MODE COTRANS NODE CONFIG OUT_DIR DOMAIN [KEYSTORE]
#   goals     the team with --ros2 on this host; the node echoes every topic and sends three
#             bad goals (each refused, its reason in summary.json) and a good one (the paper's
#             goal moved to x = 4 m); the team converges to it with every constraint held
#   loopback  the same inside a new network namespace with only loopback (unshare -n, no
#             multicast-capable interface); fails, never skips, if the namespace cannot be made
#   plain     the team without --ros2: the node sees nothing, and says so
#   failover  goals with the leader killed at t = 5 s (--kill-agent 1 --kill-at 5): agent 2, the
#             successor, steers to the goal in effect (goal 4) and the team converges to it
#   secure    goals with DDS Security: the team with --ros2 --security KEYSTORE, the node in the
#             keystore's cotrans/monitor enclave through SROS2's environment (it may publish
#             only goals)
set -u
MODE=$1
BIN=$2
NODE=$3
CONFIG=$4
OUT=$5
DOMAIN=$6
KEYSTORE=${7:-}
if [ "$MODE" = loopback ]; then
  # a new network namespace: only lo, brought up; no other interface, so no multicast at all
  unshare -n sh -c '
    ip link set lo up || { echo "FAIL: cannot bring lo up in the new namespace"; exit 1; }
    ip -o link show
    if ip -o link show | grep -v ": lo:" | grep -q .; then
      echo "FAIL: the namespace has another interface than lo"; exit 1
    fi
    exec sh "$0" goals "$@"' "$0" "$BIN" "$NODE" "$CONFIG" "$OUT" "$DOMAIN"
  RC=$?
  [ "$RC" -eq 0 ] || echo "FAIL: the loopback-only run (or unshare -n itself) exited $RC"
  exit "$RC"
fi
# the paper team: x of 2 x 12 entries, m = 4, 4 joints per agent, N + 1 = 6 nodes
SIZES="24 4 4 6"
GOOD="4 -2.2071067811865475 0.9071067811865476 1.5707963267948966"
IN_OBSTACLE="2.5 -2.2071067811865475 1 1.5707963267948966"
rm -rf "$OUT"
mkdir -p "$OUT"
unset CYCLONEDDS_URI  # the team's processes configure themselves (--ros2: the same text)
if [ "$MODE" = plain ]; then
  CYCLONEDDS_URI="file://$CONFIG" "$NODE" "$DOMAIN" 60 nothing $SIZES >"$OUT/node.log" 2>&1 &
  NODE_PID=$!
  sleep 1
  "$BIN" run --transport dds --domain "$DOMAIN" --lockstep --solver sqp-rti --duration 3 \
    --no-plots --overwrite --out "$OUT/run" >"$OUT/team.log" 2>&1
  RC=$?
  kill -TERM "$NODE_PID" 2>/dev/null
  wait "$NODE_PID"
  NRC=$?
  cat "$OUT/node.log"
  echo "team exited $RC, node $NRC"
  [ "$RC" -le 1 ] || { cat "$OUT/team.log"; echo "FAIL: the team did not run"; exit 1; }
  grep -q "ros2_node: saw nothing" "$OUT/node.log" || { echo "FAIL: the node saw the team"; exit 1; }
  [ "$NRC" -eq 0 ] || { echo "FAIL: the node exited $NRC"; exit 1; }
  exit 0
fi
SECURITY=""
DURATION=20
if [ "$MODE" = failover ]; then
  SECURITY="--kill-agent 1 --kill-at 5"  # (the run's extra options)
  DURATION=25
elif [ "$MODE" = secure ]; then
  [ -d "$KEYSTORE/enclaves/cotrans/monitor" ] || { echo "FAIL: no keystore $KEYSTORE"; exit 1; }
  export ROS_SECURITY_ENABLE=true ROS_SECURITY_STRATEGY=Enforce ROS_SECURITY_KEYSTORE="$KEYSTORE"
  export ROS_SECURITY_ENCLAVE_OVERRIDE=/cotrans/monitor
  SECURITY="--security $KEYSTORE"
elif [ "$MODE" != goals ]; then
  echo "dds_ros2.sh: unknown mode $MODE"
  exit 2
fi
CYCLONEDDS_URI="file://$CONFIG" "$NODE" "$DOMAIN" 240 goals $SIZES $GOOD $IN_OBSTACLE \
  >"$OUT/node.log" 2>&1 &
NODE_PID=$!
sleep 1
"$BIN" run --transport dds --ros2 $SECURITY --domain "$DOMAIN" --lockstep --solver sqp-rti \
  --duration $DURATION --no-plots --overwrite --out "$OUT/run" >"$OUT/team.log" 2>&1
RC=$?
wait "$NODE_PID"
NRC=$?
cat "$OUT/node.log"
grep "goal" "$OUT/team.log"
echo "team exited $RC, node $NRC"
fail=0
[ "$RC" -eq 0 ] || { tail -30 "$OUT/team.log"; echo "FAIL: the team exited $RC (0: converged)"; fail=1; }
[ "$NRC" -eq 0 ] || { echo "FAIL: the node exited $NRC"; fail=1; }
/usr/bin/python3 - "$OUT/run/summary.json" "$MODE" <<'PY' || fail=1
import json, sys
s = json.load(open(sys.argv[1]))
if sys.argv[2] == "failover":
    f = s["transport"]["failover"]
    print("summary.json transport.failover: failovers", f["failovers"], "at", f["failover_times_s"])
    if f["failovers"] != 1:
        print("FAIL: no failover")
        sys.exit(1)
g = s["transport"]["goals"]
print("summary.json transport.goals:", json.dumps(g))
want = {"size": 1, "non_finite": 1, "obstacle": 1}
ok = (g["received"] == 4 and g["applied"] == 1 and g["rejected"] == want
      and g["final"]["id"] == 4 and g["final"]["x_des"][0] == 4.0
      and s["x_O_goal"][0] == 4.0 and s["converged"] is True
      and s["constraints"]["all_held"] is True)
if not ok:
    print("FAIL: summary.json: converged", s["converged"], "all_held",
          s["constraints"]["all_held"], "x_O_goal", s["x_O_goal"])
sys.exit(0 if ok else 1)
PY
exit $fail
