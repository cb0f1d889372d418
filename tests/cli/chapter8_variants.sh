#!/usr/bin/env bash
# Chapter 8's variants on the command line: --repeat-check unmark (8.8) gives the mailbox's hit
# map, image and tests; --intersect-tree (8.6) under mpirun gives one process's pixels, hit map
# and rays while other PUs test shares of the lists; each refuses what it cannot do.
source "$(dirname "$0")/lib.bash"
scene=$SRC/tests/data/tetra_2.nff
common=(--spd --res 32x32 -q --preview none)

expect_exit 0 "mailbox" -- "$SET_MPI" "$scene" "${common[@]}" --walk slices -o mailbox.exr \
    --hits mailbox.bin --stats mailbox.json
expect_exit 0 "unmark" -- "$SET_MPI" "$scene" "${common[@]}" --walk slices --repeat-check unmark \
    -o unmark.exr --hits unmark.bin --stats unmark.json
cmp -s mailbox.bin unmark.bin && pass "unmark: the mailbox's hit map" || fail "unmark: hit map differs"
"$EXR_EQUAL" mailbox.exr unmark.exr >/dev/null && pass "unmark: the mailbox's image" || fail "unmark: image differs"
python3 - <<'PY' && pass "unmark: the same tests, deleted entries met, more bytes" || fail "unmark: counts"
import json, sys
m, u = (json.load(open(f)) for f in ("mailbox.json", "unmark.json"))
same = all(m["per_kind"][k]["attempted"] == u["per_kind"][k]["attempted"] for k in m["per_kind"])
sys.exit(0 if same and u["intersections"]["avoided"] > 0 and u["bytes"] > m["bytes"] else 1)
PY
expect_exit 2 "unmark with the brick walk" -- "$SET_MPI" "$scene" --repeat-check unmark -q -o x.exr
expect_stderr "walk slices" "names the slice walk"
expect_exit 2 "unmark with the octree" -- "$SET_MPI" "$scene" --accel octree --walk slices \
    --repeat-check unmark -q -o x.exr
expect_stderr "accel set" "names --accel set"
expect_exit 2 "unknown repeat check" -- "$SET_MPI" "$scene" --walk slices --repeat-check stamps -q -o x.exr
expect_stderr "mailbox or unmark" "names the checks"

expect_exit 0 "one process" -- "$SET_MPI" "$scene" "${common[@]}" -o one.exr --hits one.bin --stats one.json
expect_exit 0 "np 8 merged --intersect-tree 4,0" -- mpirun_cmd -np 8 "$SET_MPI" "$scene" "${common[@]}" \
    --roles merged --scheme requests --intersect-tree 4,0 -o tree.exr --hits tree.bin --stats tree.json
same_as_single tree
python3 - <<'PY' && pass "intersect-tree: shares tested on other ranks" || fail "intersect-tree: no shares"
import json, sys
r = json.load(open("tree.json"))["mpi"]["per_rank"]
sys.exit(0 if sum(x["tree_jobs"] for x in r) > 0 and sum(x["tree_shares"] for x in r) > 0 else 1)
PY
# At np 4 (the cached scheme's PUs trace with the slice walk the options ask for) every slice
# variant gives one process's pixels, hit map and rays, cubical and with the marks.
for variant in "quadtree:--cell-store quadtree" "list:--cell-store list" "unmark:--repeat-check unmark" \
               "unmarkmarks:--repeat-check unmark --marking sphere,plane --cell-store quadtree"; do
    name=np4${variant%%:*}
    read -ra opts <<<"${variant#*:}"
    expect_exit 0 "np 4 --walk slices ${opts[*]}" -- mpirun_cmd -np 4 "$SET_MPI" "$scene" "${common[@]}" \
        --walk slices "${opts[@]}" -o "$name.exr" --hits "$name.bin" --stats "$name.json"
    same_as_single "$name"
done
# The dissertation's own scenes (scripts/experiments/gen-scenes): every variant, and the
# intersection tree at np 4, give the default's hit map.
python3 "$SRC/scripts/experiments/gen-scenes" --out scenes >/dev/null || fail "gen-scenes"
for s in image-x ec-96; do
    expect_exit 0 "$s default" -- "$SET_MPI" "scenes/$s.nff" --mode primary -q --preview none -o "$s.exr" --hits "$s.bin"
    for variant in "list:--walk slices --cell-store list" "quadtree:--walk slices --cell-store quadtree" \
                   "unmark:--walk slices --repeat-check unmark --marking sphere,plane"; do
        read -ra opts <<<"${variant#*:}"
        expect_exit 0 "$s ${opts[*]}" -- "$SET_MPI" "scenes/$s.nff" --mode primary -q --preview none \
            -o v.exr --hits "$s-${variant%%:*}.bin" "${opts[@]}"
        cmp -s "$s.bin" "$s-${variant%%:*}.bin" && pass "$s ${variant%%:*}: the default's hit map" \
            || fail "$s ${variant%%:*}: hit map differs"
    done
    expect_exit 0 "$s np 4 --intersect-tree 2,0" -- mpirun_cmd -np 4 "$SET_MPI" "scenes/$s.nff" --mode primary -q \
        --preview none --roles merged --scheme requests --intersect-tree 2,0 -o v.exr --hits "$s-tree.bin"
    cmp -s "$s.bin" "$s-tree.bin" && pass "$s intersect-tree: the default's hit map" || fail "$s intersect-tree: hit map differs"
done
expect_exit 2 "intersect-tree in one process" -- "$SET_MPI" "$scene" --scheme requests --intersect-tree 4 -q -o x.exr
expect_stderr "mpirun" "says it needs mpirun"
expect_exit 2 "intersect-tree with the cached scheme" -- "$SET_MPI" "$scene" --intersect-tree 4 -q -o x.exr
expect_stderr "scheme requests" "names --scheme requests"
expect_exit 2 "intersect-tree 3" -- "$SET_MPI" "$scene" --scheme requests --intersect-tree 3 -q -o x.exr
expect_stderr "power of 2" "says what P may be"
finish
