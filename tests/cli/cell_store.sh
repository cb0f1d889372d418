#!/usr/bin/env bash
# --cell-store (8.5): list is exactly --cell-size count --cells 1 (the same hits, counts and
# image); quadtree gives the array's hits; both need the slice walk, and list takes no --cells.
source "$(dirname "$0")/lib.bash"
scene=$SRC/tests/data/tetra_2.nff
run() {  # NAME options...
    local name=$1
    shift
    expect_exit 0 "$name" -- "$SET_MPI" "$scene" --spd --res 48x48 -q --walk slices -o "$name.exr" \
        --hits "$name.bin" --stats "$name.json" --preview none "$@"
}
run list --cell-store list
run count1 --cell-size count --cells 1
run array
run quadtree --cell-store quadtree
cmp -s list.bin count1.bin && pass "list: the hit map of --cells 1" || fail "list and --cells 1 differ"
"$EXR_EQUAL" list.exr count1.exr >/dev/null && pass "list: the image of --cells 1" || fail "list image differs"
python3 - <<'PY' && pass "list: the counts of --cells 1" || fail "list: counts differ from --cells 1"
import json, sys
a, b = (json.load(open(f)) for f in ("list.json", "count1.json"))
sys.exit(0 if a["per_kind"] == b["per_kind"] and a["cells"] == b["cells"] else 1)
PY
cmp -s array.bin quadtree.bin && pass "quadtree: the hit map of the array" || fail "quadtree and array differ"
"$EXR_EQUAL" array.exr quadtree.exr >/dev/null && pass "quadtree: the image of the array" || fail "quadtree image differs"
python3 - <<'PY' && pass "quadtree: descends levels, same cells" || fail "quadtree: no levels counted or other cells"
import json, sys
a, q = (json.load(open(f)) for f in ("array.json", "quadtree.json"))
levels = sum(k.get("cell_levels", 0) for k in q["per_kind"].values())
sys.exit(0 if levels > 0 and a["cells"] == q["cells"] and a["empty_cells_pct"] == q["empty_cells_pct"] else 1)
PY
expect_exit 2 "quadtree without --walk slices" -- "$SET_MPI" "$scene" --cell-store quadtree -q -o x.exr
expect_stderr "walk slices" "names the slice walk"
expect_exit 2 "list with --cells" -- "$SET_MPI" "$scene" --walk slices --cell-store list --cells 4 -q -o x.exr
expect_stderr "cells 1" "says what list is"
expect_exit 2 "unknown store" -- "$SET_MPI" "$scene" --walk slices --cell-store tree -q -o x.exr
expect_stderr "array, list or quadtree" "names the stores"
finish
