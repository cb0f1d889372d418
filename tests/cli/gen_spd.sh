#!/usr/bin/env bash
# scripts/experiments/gen-spd: balls, mount and tetra at sizes 1 and 2 come out byte for byte as
# the SPD programs write them (the copies in tests/data, so no shared folder is needed), a
# terrain has its 2 N^2 triangles, the same bytes for the same seed, and renders in set_mpi;
# --check-only finds a changed vertex and names its line; bad arguments are refused by name.
source "$(dirname "$0")/lib.bash"
gen() { python3 "$SRC/scripts/experiments/gen-spd" --out scenes "$@"; }

expect_exit 0 "gen-spd --check, sizes 1 and 2, against tests/data" -- \
    gen --check --reference "$SRC/tests/data" balls 1 2 mount 1 2 tetra 1 2 terrain 8
grep -q "^all checks passed (7 files" out.txt && pass "--check: all passed" || fail "--check output: $(tail -3 out.txt)"
for name in balls_1 balls_2 mount_1 mount_2 tetra_1 tetra_2; do
    cmp -s "scenes/$name.nff" "$SRC/tests/data/$name.nff" && pass "$name.nff: the SPD's bytes" \
        || fail "$name.nff differs from tests/data: $(cmp "scenes/$name.nff" "$SRC/tests/data/$name.nff" 2>&1)"
    grep -q "^ok: $name.nff: byte-identical to " out.txt || fail "--check did not compare $name.nff"
done
grep -q "^ok: terrain_8.nff: 0 spheres, 128 triangles, 0 other polygons" out.txt \
    && pass "--check counts terrain_8's 128 triangles" || fail "terrain_8 count: $(grep terrain_8 out.txt)"
left=$(ls -A scenes | grep -v -E '^(balls|mount|tetra)_[12]\.nff$|^terrain_8\.nff$' || true)
[[ -z $left ]] && pass "no temporary files left" || fail "files left in scenes/: $left"

# The same seed gives the same bytes, another seed other heights.
python3 "$SRC/scripts/experiments/gen-spd" --out again terrain 8 >/dev/null 2>&1
python3 "$SRC/scripts/experiments/gen-spd" --out seed2 --seed 2 terrain 8 >/dev/null 2>&1
cmp -s scenes/terrain_8.nff again/terrain_8.nff && pass "terrain_8: deterministic" \
    || fail "terrain_8 differs between runs"
cmp -s scenes/terrain_8.nff seed2/terrain_8.nff && fail "terrain_8: --seed 2 changes nothing" \
    || pass "terrain_8: --seed 2 gives other heights"

expect_exit 0 "set_mpi renders terrain_8" -- \
    "$SET_MPI" scenes/terrain_8.nff --res 32x32 -q -o terrain.exr --stats terrain.json
python3 - terrain.json <<'PY' && pass "set_mpi: 128 triangles, the terrain in view" \
    || fail "set_mpi on terrain_8: $(head -c 300 terrain.json)"
import json, sys
s = json.load(open(sys.argv[1]))
assert (s["primitives"]["triangles"], s["primitives"]["spheres"]) == (128, 0), s["primitives"]
assert s["rays"]["primary_hit"] > 32 * 32 // 4, s["rays"]
PY

# Without the reference folder only the byte comparison goes; a changed vertex is found by line.
expect_exit 0 "--check-only without a reference folder" -- gen --check-only --reference nowhere mount 2
grep -q "^note: the reference folder nowhere does not exist" out.txt && pass "--check-only says the byte comparison is skipped" \
    || fail "no note on the missing reference folder: $(head -3 out.txt)"
python3 - <<'PY'
lines = open("scenes/mount_2.nff").read().split("\n")
lines[20] = "0 0 0.5"
open("scenes/mount_2.nff", "w").write("\n".join(lines))
PY
expect_exit 1 "--check-only on a changed vertex" -- gen --check-only --reference "$SRC/tests/data" mount 2
grep -q "^FAIL: mount_2.nff: differs from .*mount_2.nff: first difference at line 21: '0 0 0.5'" out.txt \
    && pass "--check-only names mount_2.nff and line 21" || fail "--check-only output: $(grep FAIL out.txt | head -3)"

expect_exit 2 "an unknown scene" -- gen ballz 3
expect_stderr "unknown scene 'ballz'" "the unknown scene is named"
expect_exit 2 "size 0" -- gen tetra 0
expect_stderr "argument SIZE: tetra size factor 0 out of range" "the bad size is named"
expect_exit 2 "a seed that is no number" -- gen --seed x terrain 8
expect_stderr "argument --seed" "--seed is named"
finish
