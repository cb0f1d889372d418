#!/usr/bin/env bash
# scripts/check/compare-builds --quick: a build against itself is identical (exit 0), and
# against the same build with other options (a wrapper that moves the camera) it reports the
# differences and exits 1.
source "$(dirname "$0")/lib.bash"
[[ -d $SRC/../shared/scenes/spd ]] || { echo "SKIP: $SRC/../shared/scenes/spd not found"; exit 77; }
compare() { python3 "$SRC/scripts/check/compare-builds" "$@" --quick --scenes tetra; }

expect_exit 0 "a build against itself" -- compare "$SET_MPI" "$SET_MPI" --out "$WORK/same.md"
grep -q "3 of 3 runs identical" "$WORK/same.md" && pass "report: 3 of 3 identical" || fail "report: $(tail -3 "$WORK/same.md")"
grep -q "^Machine: .* cores" "$WORK/same.md" && grep -q "^Date: 20" "$WORK/same.md" &&
    grep -q "^Command: \`scripts/check/compare-builds " "$WORK/same.md" &&
    pass "report names the command, the machine and the date" || fail "no command, machine or date line"

printf '#!/bin/bash\nexec "%s" "$@" --from 0,0,5\n' "$SET_MPI" > "$WORK/moved.sh"
chmod +x "$WORK/moved.sh"
expect_exit 1 "a build against a moved camera" -- compare "$SET_MPI" "$WORK/moved.sh"
grep -q "| differ | differ | differ: primary_hit" out.txt && pass "pixels, hit map and rays reported as differing" \
    || fail "differences not reported: $(grep tetra out.txt | head -3)"
# The same pixels, hits and rays by another walk: only the statistics (steps, tests) differ.
printf '#!/bin/bash\nexec "%s" "$@" --walk slices\n' "$SET_MPI" > "$WORK/slices.sh"
chmod +x "$WORK/slices.sh"
expect_exit 1 "a build against another walk" -- compare "$SET_MPI" "$WORK/slices.sh"
grep -q "| identical | identical | identical | differ: JSON, summary |" out.txt \
    && pass "statistics reported as differing where pixels, hits and rays agree" \
    || fail "statistics difference not reported: $(grep tetra out.txt | head -3)"
finish
