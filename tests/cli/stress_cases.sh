#!/usr/bin/env bash
# Stress cases of issue 4 at the level of whole runs, each with SET against brute force:
# a camera inside an opaque sphere (its inside is a back face: the camera sees through it), a
# camera inside an inside-visible sphere (negative radius: it sees only the sphere), a light
# inside an opaque sphere (every shadow ray from outside is blocked), rays exactly through the
# shared vertex and edges of a fan of triangles (watertight: no pixel falls through), and a
# scene translated by 1e6 and scaled by 1e-3 at load.
source "$(dirname "$0")/lib.bash"
python3 -c "import numpy" 2>/dev/null ||
    { echo "SKIP: numpy missing (python3 -m pip install -r scripts/lib/requirements.txt)"; exit 77; }
view='v
from 0 0 0.5
at 0 0 -1
up 0 1 0
angle 60
hither 0.001
resolution 32 32'
# Every primitive id of the hit map set.bin is $1 (a Python expression over the array ids).
all_ids() {
    python3 - "$1" <<'PY'
import sys
import numpy as np
raw = open("set.bin", "rb").read()
ids = np.frombuffer(raw[16:], dtype=[("id", "<i4"), ("t", "<f4")])["id"]
assert eval(sys.argv[1]).all(), np.unique(ids)
PY
}
both() {  # name, scene file, extra options: set and brute force must agree
    local name=$1 file=$2; shift 2
    expect_exit 0 "$name set" -- "$SET_MPI" "$file" --mode primary --hits set.bin -o s.exr --stats s.json "$@" -q
    expect_exit 0 "$name classical" -- "$SET_MPI" "$file" --mode primary --accel classical --hits cls.bin -o c.exr "$@" -q
    cmp -s set.bin cls.bin && pass "$name: SET equals brute force" || fail "$name: SET and brute force differ"
}
# Camera at z = 0.5 inside an opaque unit sphere; a polygon at z = -3 behind it.
printf '%s\nl 0 0 0.2\nf 1 0 0 1 0 1 0 1\ns 0 0 0 1\np 4\n-9 -9 -3\n9 -9 -3\n9 9 -3\n-9 9 -3\n' "$view" > input_inside.nff
both "camera inside an opaque sphere" input_inside.nff
all_ids "ids == 1" || fail "the camera inside an opaque sphere should see the polygon (id 1) everywhere"
printf '%s\nl 0 0 0.2\nf 1 0 0 1 0 1 0 1\ns 0 0 0 -1\np 4\n-9 -9 -3\n9 -9 -3\n9 9 -3\n-9 9 -3\n' "$view" > input_insidevis.nff
both "camera inside an inside-visible sphere" input_insidevis.nff
all_ids "ids == 0" || fail "inside an inside-visible sphere the camera should see the sphere (id 0) everywhere"
# A light inside an opaque sphere above a floor: every shadow ray is blocked.
printf 'v\nfrom 0 -6 4\nat 0 0 0\nup 0 0 1\nangle 45\nhither 0.01\nresolution 24 24\nl 0 0 2\nf 1 1 1 1 0 1 0 1\ns 0 0 2 0.5\np 4\n-5 -5 0\n5 -5 0\n5 5 0\n-5 5 0\n' > input_light.nff
for accel in set classical; do
    expect_exit 0 "light inside a sphere $accel" -- "$SET_MPI" input_light.nff --accel $accel -o l.exr --stats l-$accel.json -q
done
python3 - <<'PY' || fail "a light inside an opaque sphere must be blocked for every point outside"
import json
a, b = (json.load(open(f"l-{x}.json"))["rays"] for x in ("set", "classical"))
assert a == b, (a, b)
assert a["shadow"] > 100 and a["shadow_blocked"] == a["shadow"], a
PY
# A fan of 8 triangles around the vertex the centre ray goes through exactly, seen head on.
fan="$view"$'\nl 0 0 1\nf 1 1 1 1 0 1 0 1'
for k in 0 1 2 3 4 5 6 7; do
    read -r x0 y0 x1 y1 < <(python3 -c "import math;a=$k*math.pi/4;b=a+math.pi/4;print(f'{3*math.cos(a):.17g} {3*math.sin(a):.17g} {3*math.cos(b):.17g} {3*math.sin(b):.17g}')")
    fan+=$'\n'"p 3"$'\n'"0 0 -1"$'\n'"$x0 $y0 -1"$'\n'"$x1 $y1 -1"
done
printf '%s\n' "$fan" > input_fan.nff
both "rays through a shared vertex and edges" input_fan.nff --res 33x33
all_ids "ids >= 0" || fail "a ray fell through the watertight fan"
# Far from the origin and small: the hit ids of the untransformed scene, for spheres and a
# polygon (balls), and cones and spheres (tree).
for name in balls_2 tree_1; do
    scene=$SRC/tests/data/$name.nff
    expect_exit 0 "$name plain" -- "$SET_MPI" "$scene" --mode primary --res 48x48 --hits plain.bin -o p.exr -q
    expect_exit 0 "$name moved" -- "$SET_MPI" "$scene" --mode primary --res 48x48 --hits moved.bin \
        -o m.exr --scale 1e-3 --translate 1e6,-1e6,1e6 -q
    python3 - <<'PY' || fail "$name moved to 1e6 and scaled by 1e-3 changes its hit ids"
import numpy as np
def ids(p):
    raw = open(p, "rb").read()
    return np.frombuffer(raw[16:], dtype=[("id", "<i4"), ("t", "<f4")])["id"]
a, b = ids("plain.bin"), ids("moved.bin")
assert (a == b).mean() >= 0.999, (a != b).sum()
PY
done
finish
