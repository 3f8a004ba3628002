#!/bin/sh
# Ctrl-C (SIGINT) to `cotrans run --transport dds` mid-run: it shuts the team down, exits 130,
# and leaves no process of its domain and no shared-memory file behind.
# Usage: dds_interrupt.sh COTRANS OUT_DIR DOMAIN
set -u
BIN=$1
OUT=$2
DOMAIN=$3
shm_before=$(ls /dev/shm | grep -c -i -E 'iox|iceoryx|cyclone|dds')
"$BIN" run --transport dds --solver sqp-rti --domain "$DOMAIN" --delay-ms 30 --no-plots \
  --out "$OUT" --overwrite &
RUN=$!
sleep 4
kill -INT "$RUN"
T=0
while kill -0 "$RUN" 2>/dev/null; do
  sleep 0.1
  T=$((T + 1))
  if [ $T -gt 150 ]; then echo "run still alive 15 s after SIGINT"; kill -9 "$RUN"; exit 1; fi
done
wait "$RUN"
RC=$?
echo "run exited with $RC"
[ $RC -eq 130 ] || exit 1
if pgrep -f -- "--domain $DOMAIN " >/dev/null; then
  echo "processes of domain $DOMAIN left:"; pgrep -a -f -- "--domain $DOMAIN "; exit 1
fi
shm_after=$(ls /dev/shm | grep -c -i -E 'iox|iceoryx|cyclone|dds')
[ "$shm_after" -le "$shm_before" ] || { echo "shared-memory files left in /dev/shm"; exit 1; }
echo "no process and no shared-memory file left"
