#!/bin/sh
# Records the message fuzzer's seeds from a real run: a short real-time DDS run of the paper
# scenario (the shape fuzz_messages decodes against) while tools/record_samples.cpp subscribes
# to the team's topics and writes what the wire carries into fuzz/corpus/messages/recorded_*.
# The leader is killed at 0.5 s of simulated time and the team fails over (docs/transport.md,
# "Failover"), so the seeds hold samples of both configurations (epoch 0, and epoch 1 with agent
# 2 leading and robot 1 passive).
# Rerun it whenever a message type changes (the test Dds.RecordedSeedsDecodeAgainstThePaperTeam
# fails until then).
#
#   fuzz/record_corpus.sh [BUILD_DIR]     (default build/release; needs cotrans and record_samples)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
build=${1:-$root/build/release}
out=$here/corpus/messages
domain=${DOMAIN:-77}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
rm -f "$out"/recorded_*
"$build/bin/record_samples" "$domain" "$out" 4 120 &
rec=$!
"$build/bin/cotrans" run --transport dds --solver sqp-rti --no-plots --duration 6 \
  --kill-agent 1 --kill-at 0.5 --domain "$domain" --overwrite --out "$tmp/run" > "$tmp/run.log" 2>&1 || true
wait $rec
ls -l "$out"/recorded_*
