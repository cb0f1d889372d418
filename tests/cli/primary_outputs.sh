#!/usr/bin/env bash
# --mode primary writes the EXR, the PNG preview, the hit map and the statistics; octree and
# classical give byte-identical hit maps; the statistics hold the keys of interface.md.
source "$(dirname "$0")/lib.bash"
for name in tetra_2 gears_1 tree_2 teapot_1; do
    scene=$SRC/tests/data/$name.nff
    expect_exit 0 "$name octree" -- "$SET_MPI" "$scene" --mode primary --res 96x64 --accel octree \
        -o oct.exr --hits oct.bin --stats oct.json -q
    expect_exit 0 "$name classical" -- "$SET_MPI" "$scene" --mode primary --res 96x64 \
        --accel classical -o cls.exr --hits cls.bin --stats cls.json -q
    for f in oct.exr oct.png oct.bin oct.json; do [[ -s $f ]] || fail "$name: $f missing"; done
    cmp -s oct.bin cls.bin && pass "$name: octree hit map equals brute force" \
        || fail "$name: octree and classical hit maps differ"
    # 16-byte header + 8 bytes per ray.
    size=$(stat -c %s oct.bin)
    [[ $size -eq $((16 + 8 * 96 * 64)) ]] || fail "$name: hit map size $size"
    [[ $(head -c 4 oct.bin) == HITS ]] || fail "$name: hit map magic"
    python3 - oct.json cls.json <<'PY' || fail "$name: statistics JSON"
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
for k in ["scene", "accel", "ranks", "width", "height", "primitives", "rays", "intersections",
          "objects_per_ray", "hit_ratio_pct", "filter_ratio", "empty_cells_pct", "slices",
          "cells", "bytes", "time", "mpi", "schema"]:
    assert k in a, k
assert a["rays"]["primary"] == 96 * 64, a["rays"]
assert a["rays"]["primary"] == b["rays"]["primary"]
assert a["rays"]["primary_hit"] == b["rays"]["primary_hit"]
assert a["rays"]["total"] == a["rays"]["primary"] + a["rays"]["shadow"] + a["rays"]["secondary"]
i = a["intersections"]; assert i["total"] == i["attempted"] + i["avoided"]
n = sum(a["primitives"][k] for k in ["spheres", "triangles", "polygons", "cones"])
assert b["intersections"]["attempted"] >= a["intersections"]["attempted"]
assert abs(a["filter_ratio"] * i["attempted"] - n * a["rays"]["total"]) <= 1e-6 * n * a["rays"]["total"]
PY
    rm -f oct.* cls.*
done
# SET fills the slice and cell statistics of interface.md: the slice walk builds the cells,
# the default brick walk places the slices and leaves the cells to the first ray that needs them
# (none here), and says so with 0 cells.
expect_exit 0 "set stats" -- "$SET_MPI" "$SRC/tests/data/tetra_2.nff" --mode primary --res 32x32 \
    --accel set --walk slices -o set.exr --stats set.json -q
expect_exit 0 "set stats, bricks" -- "$SET_MPI" "$SRC/tests/data/tetra_2.nff" --mode primary \
    --res 32x32 --accel set -o bricks.exr --stats bricks.json -q
python3 - set.json bricks.json <<'PY' || fail "SET statistics: slices and cells"
import json, sys
s, b = (json.load(open(p)) for p in sys.argv[1:3])
assert all(s["slices"][a] > 0 for a in "xyz"), s["slices"]
assert s["cells"] > 0 and 0 <= s["empty_cells_pct"] <= 100, s
assert b["slices"] == s["slices"], (b["slices"], s["slices"])
assert b["cells"] == 0 and b["structure"]["set_brick_records"] > 0, b
assert b["bytes"] < s["bytes"], (b["bytes"], s["bytes"])
PY
# --verify-every: every 5th eye ray against brute force, in the statistics and the summary.
expect_exit 0 "verify-every" -- "$SET_MPI" "$SRC/tests/data/tetra_2.nff" --mode primary --res 32x32 \
    --verify-every 5 -o v.exr --stats v.json
python3 -c "import json, sys; v = json.load(open('v.json'))['verify']; sys.exit(not (v == {'every': 5, 'rays': 205, 'differ': 0}))" \
    && pass "verify-every: 205 rays, none differ" || fail "verify-every statistics"
expect_stderr "1 eye ray in 5 (205 rays), all the same hits" "verify-every in the summary"
expect_exit 2 "verify-every with --spp" -- "$SET_MPI" "$SRC/tests/data/tetra_2.nff" --spp 4 --verify-every 5
expect_stderr "verify-every" "the --spp conflict names --verify-every"
# --trace-pixel prints SET's walk of one ray and checks it against brute force.
expect_exit 0 "trace-pixel" -- "$SET_MPI" "$SRC/tests/data/balls_2.nff" --accel set --trace-pixel 256,300 \
    --packets on
grep -q "  box (" out.txt || fail "trace-pixel shows no boxes of the brick walk"
grep -q "brute force: the same hit" out.txt || fail "trace-pixel: SET and brute force differ"
grep -q "in a render it walks in the packet of pixels (256, 300) to (259, 303): .*its hit there: the same" out.txt \
    || fail "trace-pixel: no packet, or the packet's hit differs: $(tail -1 out.txt)"
expect_exit 0 "trace-pixel slices" -- "$SET_MPI" "$SRC/tests/data/balls_2.nff" --accel set \
    --walk slices --trace-pixel 256,300
grep -q "  slice " out.txt || fail "trace-pixel --walk slices shows no slices"
grep -q "brute force: the same hit" out.txt || fail "trace-pixel slices: SET and brute force differ"
# The ray it traces is the render's (here the SPD corner grid's): its hit is the hit map's.
for px in "5,7" "256,300" "500,11"; do
    expect_exit 0 "render for trace-pixel $px" -- "$SET_MPI" "$SRC/tests/data/mount_2.nff" --spd \
        --hits grid.bin -o grid.exr -q
    expect_exit 0 "trace-pixel $px, corner grid" -- "$SET_MPI" "$SRC/tests/data/mount_2.nff" --spd \
        --trace-pixel "$px"
    python3 - grid.bin out.txt "$px" <<'PY' || fail "trace-pixel $px: not the render's ray"
import re, struct, sys
data = open(sys.argv[1], "rb").read()
w, h = struct.unpack_from("<ii", data, 8)
x, y = map(int, sys.argv[3].split(","))
pid, t = struct.unpack_from("<if", data, 16 + 8 * (y * w + x))
log = open(sys.argv[2]).read()
m = re.search(r"nearest hit: primitive (\d+) at t=(\S+)", log)
got = (int(m.group(1)), float(m.group(2))) if m else (-1, float("inf"))
assert got[0] == pid and (pid < 0 or abs(got[1] - t) <= 1e-6 * abs(t)), (got, pid, t)
PY
done
expect_exit 2 "trace-pixel outside" -- "$SET_MPI" "$SRC/tests/data/balls_2.nff" --trace-pixel 9999,1
finish
