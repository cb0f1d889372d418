#!/usr/bin/env bash
# scripts/experiments/experiments peers --quick (issue 6, section 5) as a smoke test: set_peers is
# part of the main build wherever CMake finds Embree 3 (Debian's libembree-dev, which
# scripts/setup/install-deps installs); skipped where it was not built. It traces tetra and balls
# at 128x128 with every tracer and checks the report: a rate for every tracer and scene, and SET
# identical to brute force on every ray brute force traced; the like-for-like table (single rays
# against rtcIntersect1, packets against rtcIntersect16) has its rates.
source "$(dirname "$0")/lib.bash"
BUILD=$(cd "$(dirname "$SET_MPI")" && pwd)
[[ -x $BUILD/set_peers ]] || { echo "SKIP: $BUILD/set_peers not built (CMake found no Embree 3: apt-get install libembree-dev)"; exit 77; }
python3 -c "import matplotlib" 2>/dev/null || { echo "SKIP: python3 has no matplotlib (scripts/lib/requirements.txt)"; exit 77; }
[[ -d $SRC/../shared/scenes/spd ]] || { echo "SKIP: $SRC/../shared/scenes/spd not found"; exit 77; }

expect_exit 0 "experiments peers --quick" -- python3 "$SRC/scripts/experiments/experiments" peers --quick -- --build-dir "$BUILD" --no-build \
    --report "$WORK/peers.md" --chart "$WORK/peers.png"
python3 - "$WORK/peers.md" <<'PY' && pass "peers.md: every tracer's rate, SET exact against brute force" || fail "peers.md"
import re, sys
t = open(sys.argv[1]).read()
rates = t[t.index("## Rates"):t.index("## Like for like")]
rows = {l.split("|")[1].strip(): l for l in rates.splitlines() if l.startswith("| tetra") or l.startswith("| balls")}
assert set(rows) == {"tetra", "balls"}, rows
for name, row in rows.items():
    cells = [c.strip() for c in row.split("|")[3:8]]  # embree, embree-user, set, octree, brute
    # brute force stops after --brute-seconds: its cell then reads "0.0053 (65% of rays)"
    assert all(float(c.split()[0]) > 0 for c in cells), (name, cells)
like = t[t.index("## Like for like"):t.index("## Build seconds")]
rows = [l for l in like.splitlines() if l.startswith("| tetra") or l.startswith("| balls")]
assert len(rows) == 2 and all(float(c) > 0 for l in rows for c in l.split("|")[2:9]), rows  # rates, ratios
check = t[t.index("## Self-check"):t.index("## Reading")]
rows = [l for l in check.splitlines() if l.startswith("| tetra") or l.startswith("| balls")]
assert len(rows) == 2 and all(l.rstrip(" |").split("|")[-1].strip() == "100.000%" for l in rows), rows  # set = brute
PY
finish
