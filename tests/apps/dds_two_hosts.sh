#!/bin/sh
# The DDS team split over two hosts: two network namespaces joined by a veth pair. Host A runs
# the plant and the leader, host B the two followers; DDS discovers over unicast peers on the
# veth link only. Usage: dds_two_hosts.sh COTRANS OUT_DIR DOMAIN
set -u
BIN=$1
OUT=$2
DOMAIN=$3
A=cotransA$$
B=cotransB$$
VA=vA$$
VB=vB$$
IPA=10.213.0.1
IPB=10.213.0.2
PIDS=""
cleanup() {
  for p in $PIDS; do kill -9 "$p" 2>/dev/null; done
  ip netns del "$A" 2>/dev/null
  ip netns del "$B" 2>/dev/null
}
trap cleanup EXIT INT TERM
ip netns add "$A" && ip netns add "$B" || exit 1
ip link add "$VA" type veth peer name "$VB" || exit 1
ip link set "$VA" netns "$A" && ip link set "$VB" netns "$B" || exit 1
ip -n "$A" addr add $IPA/24 dev "$VA" && ip -n "$A" link set "$VA" up && ip -n "$A" link set lo up
ip -n "$B" addr add $IPB/24 dev "$VB" && ip -n "$B" link set "$VB" up && ip -n "$B" link set lo up
COMMON="--duration 20 --solver sqp-rti --speed-margin 0.06 --domain $DOMAIN --timeout 30 --peer $IPA --peer $IPB"
rm -rf "$OUT"
ip netns exec "$A" timeout 600 "$BIN" plant $COMMON --interface $IPA --out "$OUT" --no-plots &
PLANT=$!
PIDS="$PLANT"
ip netns exec "$A" timeout 600 "$BIN" agent --id 1 $COMMON --interface $IPA &
PIDS="$PIDS $!"
ip netns exec "$B" timeout 600 "$BIN" agent --id 2 $COMMON --interface $IPB &
PIDS="$PIDS $!"
ip netns exec "$B" timeout 600 "$BIN" agent --id 3 $COMMON --interface $IPB &
PIDS="$PIDS $!"
wait "$PLANT"
RC=$?
for p in $PIDS; do wait "$p" 2>/dev/null; done
PIDS=""
echo "plant exited with $RC"
exit $RC
