#!/usr/bin/env bash
# scripts/experiments/gen-scenes (issue 6, section 1): the dissertation's scenes load in set_mpi with the
# triangle and sphere counts they must have, at 256 x 160; EC-300 shows what EC-384 shows (only
# hidden triangles left out); --check passes, and --check-only catches a vertex off the sphere.
source "$(dirname "$0")/lib.bash"
gen() { python3 "$SRC/scripts/experiments/gen-scenes" --out scenes "$@"; }
expect_exit 0 "gen-scenes --check" -- gen --check
grep -q "^all checks passed (13 files" out.txt && pass "--check: all passed" || fail "--check output: $(tail -3 out.txt)"
grep -q "^ok: ec-384: all 1152 vertices on the sphere" out.txt && pass "--check verifies the vertices" \
    || fail "--check does not report the on-sphere check"

# name:triangles:spheres
expected="ec-24:24:0 ec-96:96:0 ec-384:384:0 ec-450:450:0 ec-100:100:0 ec-200:200:0 ec-300:300:0
          image-x:3:0 stacked-15:0:15 stacked-25:0:25 stacked-35:0:35 diagonal-5:0:5 diagonal-11:0:11"
declare -A pid
for entry in $expected; do
    name=${entry%%:*}
    "$SET_MPI" "scenes/$name.nff" --mode primary -o "$name.exr" --hits "$name.bin" --stats "$name.json" -q \
        >"$name.log" 2>&1 &
    pid[$name]=$!
done
for name in "${!pid[@]}"; do
    wait "${pid[$name]}" || fail "set_mpi on $name.nff failed: $(head -c 400 "$name.log")"
done
python3 - $expected <<'PY' && pass "set_mpi counts the primitives of all 13 scenes" || fail "primitive counts"
import json, sys
bad = []
for entry in sys.argv[1:]:
    name, tri, sph = entry.split(":")
    s = json.load(open(name + ".json"))
    got = (s["primitives"]["triangles"], s["primitives"]["spheres"], s["width"], s["height"])
    if got != (int(tri), int(sph), 256, 160) or s["rays"]["primary_hit"] == 0:
        bad.append(f"{name}: triangles, spheres, width, height {got}, expected ({tri}, {sph}, 256, 160); "
                   f"eye rays that hit {s['rays']['primary_hit']}")
    else:
        print(f"ok: {name}: {tri} triangles, {sph} spheres, {s['rays']['primary_hit']} of 40960 eye rays hit")
for line in bad:
    print("FAIL:", line)
sys.exit(1 if bad else 0)
PY
cmp -s ec-300.bin ec-384.bin && pass "ec-300 and ec-384: the same hit map" || fail "ec-300 hits differ from ec-384's"
cmp -s ec-100.bin ec-384.bin && fail "ec-100 and ec-384: the same hit map" || pass "ec-100 differs from ec-384"

# Move one vertex of ec-96 off the sphere: --check-only must say so and fail.
python3 - <<'PY'
lines = open("scenes/ec-96.nff").read().split("\n")
i = lines.index("p 3") + 1
lines[i] = " ".join(str(1.01 * float(x)) for x in lines[i].split())
open("scenes/ec-96.nff", "w").write("\n".join(lines))
PY
expect_exit 1 "--check-only on a vertex off the sphere" -- gen --check-only
grep -q "^FAIL: ec-96: all 288 vertices on the sphere" out.txt && pass "--check-only names ec-96's vertices" \
    || fail "--check-only output: $(grep FAIL out.txt | head -3)"
finish
