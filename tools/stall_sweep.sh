#!/usr/bin/env bash
# The stall fault at every sampling instant of a window (docs/transport.md, "The plan keeper"):
#   bash tools/stall_sweep.sh [--agent I] [--for D] [--from T0] [--to T1] [--transport T]
#                             [--bin path/to/cotrans] [-- extra run options]
# For each start t in [T0, T1] (step 0.1 s) it runs the paper scenario (sqp-rti, 8 s simulated)
# with agent I's computation stalled for D seconds from t, and prints one line per run that
# breached a hard constraint (exit 4) and a final count. Defaults: agent 1, 5 s, 0.3-4.0 s,
# in process.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="$root/build/release/bin/cotrans"
agent=1 for_s=5 from=0.3 to=4.0 transport=in-process
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --agent) agent="$2"; shift 2 ;;
    --for) for_s="$2"; shift 2 ;;
    --from) from="$2"; shift 2 ;;
    --to) to="$2"; shift 2 ;;
    --transport) transport="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    *) echo "stall_sweep.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
runs=0 breached=0 failed=0 refused=0
for t in $(seq "$from" 0.1 "$to"); do
  runs=$((runs + 1))
  set +e
  "$bin" run --transport "$transport" --solver sqp-rti --stall-agent "$agent" --stall-at "$t" \
    --stall-for "$for_s" --duration 8 --no-plots --overwrite --out "$work/run" "${extra[@]}" \
    > "$work/log" 2>&1
  rc=$?
  set -e
  r=$(grep -o 'refused [0-9]*' "$work/log" | awk '{print $2}' || true)
  refused=$((refused + ${r:-0}))
  if [ "$rc" -eq 4 ]; then
    breached=$((breached + 1))
    echo "stall at $t s: $(grep -o 'min obstacle clearance [-0-9.]* m' "$work/log");" \
      "$(sed -n '/HARD CONSTRAINTS VIOLATED/,/^[^ ]/p' "$work/log" | grep '^  ' | cut -c3- |
         sed 's/; [0-9]* plant states.*//' | paste -sd ';' -)"
  elif [ "$rc" -ne 0 ] && [ "$rc" -ne 1 ]; then
    failed=$((failed + 1))
    echo "stall at $t s: exit $rc"
  fi
done
echo "agent $agent stalled for $for_s s ($transport): $breached of $runs runs breached a hard" \
  "constraint, $failed failed otherwise; kept plans refused $refused times in all"
