# Sourced by the command-line tests (cli_values.sh, bench_scaling.sh): expect_2 NAME ARGS... runs
# "$BIN" ARGS and requires exit 2 with NAME in the message; a failure sets FAIL=1. The caller
# sets BIN and FAIL.
expect_2() {
  want=$1
  shift
  out=$("$BIN" "$@" 2>&1)
  rc=$?
  if [ $rc -ne 2 ]; then
    echo "FAIL (exit $rc, 2 expected): cotrans $*"; echo "$out"; FAIL=1
  elif ! printf '%s\n' "$out" | grep -q -F -e "$want"; then
    echo "FAIL (message does not name '$want'): cotrans $*"; echo "$out"; FAIL=1
  else
    echo "ok: cotrans $* -> $(printf '%s\n' "$out" | head -1)"
  fi
}
