#!/usr/bin/env bash
# Ctrl-C stops a render cleanly: exit 130, no output file, no temporary file.
source "$(dirname "$0")/lib.bash"
scene=$SRC/tests/data/gears_2.nff
"$SET_MPI" "$scene" --accel classical --res 1500x1500 --progress -o int.exr --stats int.json \
    >out.txt 2>err.txt &
pid=$!
# Wait for the progress bar (drawn once tracing has run a second), not a fixed time.
for _ in $(seq 1 600); do
    grep -q "tracing" err.txt 2>/dev/null && break
    kill -0 $pid 2>/dev/null || break
    sleep 0.1
done
grep -q "tracing" err.txt || fail "the render never showed progress"
kill -INT $pid
wait $pid
code=$?
[[ $code -eq 130 ]] && pass "exit 130 after SIGINT" || fail "exit $code after SIGINT"
expect_stderr "interrupted" "says it was interrupted"
expect_no_files "interrupt"
finish
