#!/usr/bin/env bash
# Runs ctest N times in a row while a busy loop keeps every core loaded, and reports the flake
# rate (issue 19, item 7: no timing-fragile assertions). The busy loops inherit this script's
# nice level, so run it as `nice -n 10 tools/stress_ctest.sh` on a shared machine: the tests and
# the load then compete on equal terms.
#
#   tools/stress_ctest.sh [-n RUNS] [-b BUSY_LOOPS] [-d BUILD_DIR] [-- CTEST_ARGS...]
#
# Defaults: 10 runs, one busy loop per core (nproc), build/py, `ctest -j2`. Extra arguments after
# `--` go to ctest (e.g. `-- -R 'Device|Udp|Daemon|Rig'`). Exit status: 0 if every run passed.
# With STRESS_CMD set, that command (run by bash) replaces ctest, e.g. a pytest invocation.
set -u

runs=10
busy=$(nproc)
build_dir=build/py
while [[ $# -gt 0 ]]; do
  case "$1" in
    -n) runs="$2"; shift 2 ;;
    -b) busy="$2"; shift 2 ;;
    -d) build_dir="$2"; shift 2 ;;
    --) shift; break ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "stress_ctest.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
ctest_args=("$@")

set -m  # background jobs get process groups of their own: cleanup stops a run with its tests
pids=()
run_pid=
cleanup() {
  [[ -n "$run_pid" ]] && kill -- "-$run_pid" 2>/dev/null
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
}
trap cleanup EXIT
trap 'exit 130' INT TERM

for ((i = 0; i < busy; ++i)); do
  sh -c 'while :; do :; done' &
  pids+=("$!")
done
echo "stress_ctest: $busy busy loop(s) on $(nproc) core(s) (pids ${pids[*]}), $runs run(s)"

failed_runs=0
failed_tests=0
log_dir=$(mktemp -d /tmp/stress_ctest.XXXXXX)
for ((r = 1; r <= runs; ++r)); do
  log="$log_dir/run$r.log"
  start=$(date +%s)
  # In the background, so that a signal reaches the trap at once (and cleanup stops the run).
  if [[ -n "${STRESS_CMD:-}" ]]; then
    bash -c "$STRESS_CMD" >"$log" 2>&1 &
  else
    ctest --test-dir "$build_dir" -j2 --output-on-failure "${ctest_args[@]}" >"$log" 2>&1 &
  fi
  run_pid=$!
  wait "$run_pid"
  rc=$?
  run_pid=
  secs=$(($(date +%s) - start))
  if [[ $rc -eq 0 ]]; then
    echo "run $r/$runs: ok (${secs} s)"
  else
    failed_runs=$((failed_runs + 1))
    # ctest lists failures after "The following tests FAILED:"; pytest prints "FAILED ...".
    names=$(sed -n '/The following tests FAILED:/,$p' "$log" | grep -E '^\s+[0-9]+ - ' ||
            grep -E '^(FAILED|ERROR) ' "$log")
    n=$(printf '%s\n' "$names" | grep -c . || true)
    [[ $n -eq 0 ]] && n=1
    failed_tests=$((failed_tests + n))
    echo "run $r/$runs: FAILED (exit $rc, ${secs} s, log $log)"
    [[ -n "$names" ]] && printf '%s\n' "$names" | sed 's/^/    /'
  fi
done
echo "stress_ctest: $failed_runs of $runs run(s) failed ($failed_tests failing test(s)); flake rate $(
  awk -v f="$failed_runs" -v n="$runs" 'BEGIN { printf "%.0f%%", n ? 100 * f / n : 0 }')"
echo "stress_ctest: logs in $log_dir"
[[ $failed_runs -eq 0 ]]
