#!/usr/bin/env bash
# The timing tests on a busy machine: `ctest -L timing` (without the qemu guests, which are
# timing tests of their own guest) while stress-ng keeps both cores and the disk busy
# (`stress-ng --cpu 2 --io 1`, as issue 10 asks). A timing test must fail only when the property
# it names is broken, and a shared CI machine is this busy. scripts/test runs it after the suite.
#
#   timing_under_load.sh BUILD_DIR [REPEAT]      (REPEAT: passes in a row, default 1)
set -u
build=$1
repeat=${2:-1}
command -v stress-ng >/dev/null || { echo "stress-ng is missing (scripts/setup installs it)"; exit 1; }
stress-ng --cpu 2 --io 1 --timeout 3600s --quiet &
load=$!
trap 'kill "$load" 2>/dev/null; wait "$load" 2>/dev/null' EXIT
sleep 1
kill -0 "$load" || { echo "stress-ng did not start"; exit 1; }
rc=0
for pass in $(seq "$repeat"); do
    echo "=== pass $pass of $repeat under stress-ng --cpu 2 --io 1"
    ctest --test-dir "$build" -L timing -LE "qemu|soak" --output-on-failure --timeout 600 || { rc=1; break; }
done
exit "$rc"
