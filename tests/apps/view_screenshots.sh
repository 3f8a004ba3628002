#!/bin/sh
# view_screenshots.sh HTML OUT_DIR T_EARLY T_LATE: headless Chromium opens the page `cotrans
# view` wrote at two times (?t=, which pauses there) and takes a screenshot of each
# (OUT_DIR/early.png, OUT_DIR/late.png); then tests/apps/view_pixels.py checks them. First the
# page's script must have run to its end (body data-ready="1") and shown the time asked for
# (VIEW_DOM_CHECK=0 skips that: the test that feeds the pixel checks a blank page). WebGL runs
# on SwiftShader, Chromium's software renderer (--enable-unsafe-swiftshader: no GPU here).
set -u
html=$1 out=$2 early=$3 late=$4
here=$(cd "$(dirname "$0")" && pwd)
browser=$(command -v chromium || command -v chromium-browser) || {
  echo "chromium not found (scripts/install-deps.sh installs it)"; exit 1; }
mkdir -p "$out" || exit 1
profile=$(mktemp -d) || exit 1
trap 'rm -rf "$profile"' EXIT
flags="--headless --disable-gpu --no-sandbox --enable-unsafe-swiftshader --hide-scrollbars
  --no-first-run --user-data-dir=$profile --window-size=900,600 --virtual-time-budget=10000"
if [ "${VIEW_DOM_CHECK:-1}" != 0 ]; then
  # shellcheck disable=SC2086
  timeout 120 "$browser" $flags --dump-dom "file://$html?t=$late" > "$out/dom.html" 2> "$out/dom.log"
  if ! grep -q 'data-ready="1"' "$out/dom.html"; then
    echo "the page's script did not run to its end:"; tail -n 20 "$out/dom.log"; exit 1
  fi
  want=$(printf 't = %.2f s' "$late")
  grep -q "<span id=\"time\">$want" "$out/dom.html" || {
    echo "the page does not show $want:"; grep -o '<span id="time">[^<]*' "$out/dom.html"; exit 1; }
fi
for which in early late; do
  if [ "$which" = early ]; then t=$early; else t=$late; fi
  rm -f "$out/$which.png"
  # shellcheck disable=SC2086
  timeout 120 "$browser" $flags --screenshot="$out/$which.png" "file://$html?t=$t" \
    > "$out/$which.log" 2>&1
  if [ ! -s "$out/$which.png" ]; then
    echo "no screenshot at t = $t:"; cat "$out/$which.log"; exit 1
  fi
done
exec /usr/bin/python3 "$here/view_pixels.py" "$out/early.png" "$out/late.png"
