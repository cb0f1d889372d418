#!/usr/bin/env bash
# --preview none: the EXR and nothing in PNG (neither the preview nor --aov cost's heat maps),
# in both modes, the image unchanged; --preview FILE still writes FILE.
source "$(dirname "$0")/lib.bash"
scene=$SRC/tests/data/tetra_2.nff
expect_exit 0 "spd, preview" -- "$SET_MPI" "$scene" --spd --res 32x32 -q -o with.exr --aov cost
expect_exit 0 "spd, no preview" -- "$SET_MPI" "$scene" --spd --res 32x32 -q -o none.exr --aov cost \
    --preview none
[[ -s with.png && -s with-cost-tests.png ]] && pass "the preview and heat maps by default" \
    || fail "the default wrote no preview"
[[ -s none.exr ]] && pass "no preview: the EXR written" || fail "no preview: no EXR"
ls ./*.png | grep -q '^./none' && fail "no preview: a PNG was written: $(ls ./none*.png)" \
    || pass "no preview: no PNG at all"
"$EXR_EQUAL" with.exr none.exr >/dev/null && pass "no preview: the same pixels" || fail "the EXR changed with --preview none"
expect_exit 0 "primary, no preview" -- "$SET_MPI" "$scene" --mode primary --res 32x32 -q \
    -o prim.exr --preview none
[[ -s prim.exr && ! -e prim.png ]] && pass "primary: EXR, no PNG" || fail "primary: --preview none"
expect_exit 0 "named preview" -- "$SET_MPI" "$scene" --spd --res 32x32 -q -o named.exr \
    --preview elsewhere.png
[[ -s elsewhere.png && ! -e named.png ]] && pass "--preview FILE writes FILE" || fail "--preview FILE"
finish
