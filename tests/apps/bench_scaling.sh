#!/bin/sh
# `cotrans bench --scaling` (docs/scaling.md): a small study runs and writes its files with one
# row per team size and controller, numbers that agree with each other, and a figure; bad
# options exit 2 naming the option. Usage: bench_scaling.sh COTRANS WORK_DIR
set -u
. "$(dirname "$0")/expect_2.sh"  # expect_2 NAME-IN-MESSAGE ARGS...
BIN=$1
WORK=$2
rm -rf "$WORK"
mkdir -p "$WORK"
cd "$WORK" || exit 1
FAIL=0
expect_2 "--sizes" bench --scaling --sizes 1
expect_2 "--sizes" bench --scaling --sizes 2,17
expect_2 "--sizes" bench --scaling --sizes 3,3
expect_2 "--sizes" bench --scaling --sizes two
expect_2 "--controllers" bench --scaling --controllers both
expect_2 "--duration" bench --scaling --duration 0
expect_2 "no SCENARIO expected" bench --scaling "$WORK/paper.yaml"
expect_2 "--sizes: needs --scaling" bench --sizes 2
expect_2 "--solver" bench --scaling --solver nope
[ -e "$WORK/out" ] && { echo "FAIL: a refused study wrote $WORK/out"; FAIL=1; }

# the study: 2 and 4 agents, both controllers, 4 s; exit 0 (converged, all held) or 1 (held,
# not converged in 4 s), never 4
"$BIN" bench --scaling --sizes 2,4 --duration 4 --out "$WORK/study" > "$WORK/study.log" 2>&1
rc=$?
cat "$WORK/study.log"
if [ $rc -ne 0 ] && [ $rc -ne 1 ]; then echo "FAIL: exit $rc"; FAIL=1; fi
for f in scaling.csv scaling.json plot_scaling.py scaling.png; do
  [ -s "$WORK/study/$f" ] || { echo "FAIL: no $f"; FAIL=1; }
done
/usr/bin/python3 - "$WORK/study" <<'PY' || FAIL=1
import csv, json, math, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/scaling.csv")))
meta = json.load(open(d + "/scaling.json"))
ok = True
def check(cond, what):
    global ok
    if not cond:
        print("FAIL:", what); ok = False
check([(r["agents"], r["controller"]) for r in rows] ==
      [("2", "decentralized"), ("2", "centralized"), ("4", "decentralized"), ("4", "centralized")],
      "rows: one per size and controller, in order")
check(len(meta["runs"]) == 4 and meta["sizes"] == [2, 4] and meta["solver"] == "sqp-rti",
      "scaling.json: runs, sizes, default solver sqp-rti")
check(meta["machine"]["cpu"] != "" and meta["machine"]["cores"] > 0, "machine named")
for r in rows:
    n = int(r["agents"]); dec = r["controller"] == "decentralized"
    f = lambda k: float(r[k])
    check(r["constraints_held"] == "1", f"{n} {r['controller']}: constraints held")
    check(int(r["samples"]) == 40, f"{n}: 40 samples")
    check(f("model_evaluation_us") > 0, "unit measured")
    check(abs(f("solve_p50_evaluations") - 1e3 * f("solve_p50_ms") / f("model_evaluation_us"))
          <= 1e-3 * f("solve_p50_evaluations"), "evaluations = ms / unit")
    # centralized: the one solve is the team's compute; decentralized: each sample's sum of the
    # agents' solves, whose median is at least the median solve
    if dec:
        check(f("team_compute_p50_ms") >= f("solve_p50_ms") - 1e-9, "team compute >= solve")
    else:
        check(abs(f("team_compute_p50_ms") - f("solve_p50_ms")) < 1e-9, "team compute = solve")
    check(abs(f("plant_and_loop_s") - (f("wall_time_s") - f("solve_total_s"))) < 1e-4,
          "plant share = wall - solves")
    if dec:
        check(f("prediction_messages_per_sample") == n, f"{n}: one prediction per agent")
        check(f("prediction_bytes_per_sample") > 400 * n, "bytes per sample")
    else:
        check(f("prediction_messages_per_sample") == 0, "centralized: no predictions")
dec = [r for r in rows if r["controller"] == "decentralized"]
check(float(dec[1]["prediction_bytes_per_sample"]) > float(dec[0]["prediction_bytes_per_sample"]),
      "more agents, more bytes")
sys.exit(0 if ok else 1)
PY
[ $FAIL -eq 0 ] && echo "all checks passed"
exit $FAIL
