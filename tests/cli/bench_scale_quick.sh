#!/usr/bin/env bash
# scripts/bench/bench-scale as a smoke test: `--quick` generates the two smallest terrains and
# mounts (scripts/experiments/gen-spd), measures SET on one and two threads and the octree,
# and writes its table and log-log plot; every row holds numbers, and the faces per fine box
# follow --set-budget auto (6 below 50,000 primitives). A few seconds.
source "$(dirname "$0")/lib.bash"
python3 -c "import matplotlib" 2>/dev/null || { echo "SKIP: python3 has no matplotlib (scripts/lib/requirements.txt)"; exit 77; }
export SETMPI_BUILD=$(cd "$(dirname "$SET_MPI")" && pwd)  # the binary under test

expect_exit 0 "bench-scale --quick" -- python3 "$SRC/scripts/bench/bench-scale" --quick --no-embree \
    --scene-dir "$WORK/scenes" --out "$WORK/scale.md" --plot "$WORK/scale.png"
[[ -s $WORK/scale.png ]] && pass "plot written" || fail "plot missing"
python3 - "$WORK/scale.md" <<'PY' && pass "table: four scenes, every SET figure there" || fail "table check"
import sys
rows = [l for l in open(sys.argv[1]) if l.startswith("| ") and not l.startswith("| scene")]
assert [r.split("|")[1].strip() for r in rows] == ["terrain_56", "terrain_112", "mount_6", "mount_7"], rows
for r in rows:
    cells = [c.strip() for c in r.split("|")[1:-1]]
    assert all(cells[i] for i in range(12)), r   # SET and octree columns filled
    assert float(cells[2]) > 0 and float(cells[8]) > 0, r
PY
# Bad arguments: one message naming the option, non-zero exit.
expect_exit 2 "unknown series" -- python3 "$SRC/scripts/bench/bench-scale" --series nope
expect_stderr "--series: 'nope'" "the series error names the option"
finish
