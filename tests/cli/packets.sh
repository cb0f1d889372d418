#!/usr/bin/env bash
# SET's packets (--packets, on by default where the build has AVX) change how eye rays and
# their shadow rays walk, never what they hit: in every mode, with the SPD corner grid, an image width that is not a multiple of the 4 x 4
# tiles and two threads, the pixels, hit maps and ray counts equal those of every eye ray
# walking alone; and the packets are really walked (fewer eye-ray steps).
source "$(dirname "$0")/lib.bash"
EXR_EQUAL="$(dirname "$SET_MPI")/exr_equal"
for scene in balls_2 mount_2 tetra_2; do
    for mode in primary secondary shade; do
        for grid in "--res 37x29" "--res 40x40 --spd"; do
            [[ $mode != shade && $grid == *--spd* ]] && continue
            what="$scene $mode $grid"
            args=("$SRC/tests/data/$scene.nff" --mode "$mode" $grid --threads 2 -q)
            hits=()  # a hit map where the mode has one
            [[ $mode != shade || $grid == *--spd* ]] && hits=(--hits)
            rm -f on.bin off.bin
            expect_exit 0 "$what, packets" -- "$SET_MPI" "${args[@]}" --packets on -o on.exr \
                ${hits:+"${hits[@]}" on.bin} --stats on.json || continue
            expect_exit 0 "$what, alone" -- "$SET_MPI" "${args[@]}" --packets off -o off.exr \
                ${hits:+"${hits[@]}" off.bin} --stats off.json || continue
            "$EXR_EQUAL" on.exr off.exr >cmp.txt && pass "$what: same pixels" \
                || fail "$what: pixels differ: $(cat cmp.txt)"
            if ((${#hits[@]})); then
                cmp -s on.bin off.bin && pass "$what: same hit map" || fail "$what: hit maps differ"
            fi
            python3 - on.json off.json <<'PY' && pass "$what: counts" || fail "$what: counts"
import json, sys
on, off = (json.load(open(p)) for p in sys.argv[1:3])
assert on["rays"] == off["rays"], (on["rays"], off["rays"])
steps_on, steps_off = on["per_kind"]["eye"]["steps"], off["per_kind"]["eye"]["steps"]
assert 2 * steps_on < steps_off, (steps_on, steps_off)
PY
        done
    done
done
expect_exit 2 "bad --packets value" -- "$SET_MPI" "$SRC/tests/data/balls_2.nff" --packets maybe
expect_stderr "--packets" "names --packets"
finish
