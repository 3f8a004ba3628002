#!/bin/sh
# The progress line of `cotrans run` (docs/outputs.md, "Progress"): on a terminal (a
# pseudo-terminal from util-linux's `script`), one line redrawn in place with the simulated time,
# the percentage, the ETA and the object's error, ended before the summary; none with --quiet
# (which also drops the informational lines, here the one about a previous run's outputs
# removed), none when stderr is a file (stdout still on the terminal), and the run's files the
# same either way.
# Usage: run_progress.sh COTRANS OUT_DIR
set -u
BIN=$1
OUT=$2
rm -rf "$OUT"
mkdir -p "$OUT"
command -v script >/dev/null 2>&1 || { echo "FAIL: no script (util-linux / bsdutils)"; exit 1; }
RUN="$BIN run --solver sqp-rti --duration 2 --no-plots"
fail=0
say() { echo "FAIL: $*"; fail=1; }

# 1. a terminal: the line, redrawn, reaching 100 %, ended by a newline before the summary
script -qec "$RUN --out '$OUT/tty'" /dev/null > "$OUT/tty.log" 2>&1
tr '\r' '\n' < "$OUT/tty.log" > "$OUT/tty.lines"
grep -q '^t = [0-9.]* / 2\.00 s .*%  ETA [0-9:-]*  object error [0-9.e+-]* m, [0-9.e+-]* rad' \
  "$OUT/tty.lines" || say "no progress line on a terminal"
grep -q '^t = 2\.00 / 2\.00 s  100\.0%' "$OUT/tty.lines" || say "the progress line never reached 100 %"
grep -q "$(printf '\033')\[K" "$OUT/tty.log" || say "the line is not erased to its end when redrawn"
grep -q "rad$(printf '\033')\[K$(printf '\r')*\$" "$OUT/tty.log" ||
  say "the last progress line is not ended by a newline"
grep -q '^scenario paper ' "$OUT/tty.lines" || say "no summary on a terminal"

# 2. --quiet on a terminal: no progress line, no "removed ... previous run"; summary and files
script -qec "$RUN --out '$OUT/tty' --overwrite --quiet" /dev/null > "$OUT/quiet.log" 2>&1
if grep -q 'ETA' "$OUT/quiet.log"; then say "a progress line with --quiet"; fi
if grep -q 'removed' "$OUT/quiet.log"; then say "an informational line with --quiet"; fi
grep -q '^scenario paper ' "$OUT/quiet.log" || say "no summary with --quiet"
grep -q 'wrote .*summary.json' "$OUT/quiet.log" || say "no list of files with --quiet"
# the same, without --quiet: the informational line is there (so the check above can fail)
script -qec "$RUN --out '$OUT/tty' --overwrite" /dev/null > "$OUT/loud.log" 2>&1
grep -q 'removed .* previous run' "$OUT/loud.log" || say "no informational line without --quiet"

# 3. stderr a file, stdout on the terminal: nothing extra on either
script -qec "$RUN --out '$OUT/file' 2> '$OUT/file.err'" /dev/null > "$OUT/file.log" 2>&1
if grep -q 'ETA' "$OUT/file.err" "$OUT/file.log"; then say "a progress line with stderr a file"; fi
if grep -q "$(printf '\r')" "$OUT/file.err"; then say "a carriage return in the stderr file"; fi
grep -q '^scenario paper ' "$OUT/file.log" || say "no summary on stdout"
cmp "$OUT/tty/trajectory.csv" "$OUT/file/trajectory.csv" ||
  say "the trajectory depends on the progress line"

if [ $fail -ne 0 ]; then
  echo "--- terminal output:"; cat -v "$OUT/tty.log" | head -n 20
  exit 1
fi
echo "progress line: $(grep -c '^t = ' "$OUT/tty.lines") redraws; none with --quiet or stderr a file"
