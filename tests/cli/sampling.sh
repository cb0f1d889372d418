#!/usr/bin/env bash
# Supersampling, adaptive sampling and the adaptive tree depth: deterministic (the same image
# whatever the threads), they save the rays the statistics say, and --spd refuses them.
source "$(dirname "$0")/lib.bash"
scene=$SRC/tests/data/balls_2.nff
run() { expect_exit 0 "$1" -- "$SET_MPI" "$scene" --res 40x40 "${@:2}" -q; }
run "spp 8 adaptive, 1 thread" --spp 8 --adaptive 0.05 -o a1.exr --stats a1.json --threads 1
run "spp 8 adaptive, 2 threads" --spp 8 --adaptive 0.05 -o a2.exr --stats a2.json --threads 2
cmp -s a1.png a2.png && pass "same image with 1 and 2 threads" || fail "adaptive image depends on threads"
# --threads 2 also compresses the EXR on two threads: the same pixels.
"$(dirname "$SET_MPI")/exr_equal" a1.exr a2.exr >cmp.txt && pass "same EXR pixels with 1 and 2 threads" \
    || fail "EXR written on 2 threads differs: $(cat cmp.txt)"
run "spp 8" --spp 8 -o full.exr --stats full.json
run "cutoff" --cutoff 0.3 -o cut.exr --stats cut.json
run "plain" -o plain.exr --stats plain.json
python3 - a1.json full.json cut.json plain.json <<'PY' || fail "saved-ray statistics"
import json, sys
a, full, cut, plain = (json.load(open(p)) for p in sys.argv[1:5])
n = 40 * 40
assert full["rays"]["primary"] == 8 * n, full["rays"]
saved = a["saved"]["eye_rays_adaptive_sampling"]
assert saved > 0, a["saved"]
assert a["rays"]["primary"] + saved == 8 * n, (a["rays"], saved)
assert cut["saved"]["rays_below_cutoff"] > 0, cut["saved"]
assert cut["rays"]["secondary"] < plain["rays"]["secondary"], (cut["rays"], plain["rays"])
assert plain["saved"]["rays_below_cutoff"] == 0 and plain["saved"]["eye_rays_adaptive_sampling"] == 0
PY
expect_exit 2 "spd with cutoff" -- "$SET_MPI" "$scene" --spd --cutoff 0.1
expect_stderr "--spd" "names --spd"
expect_exit 2 "adaptive without spp" -- "$SET_MPI" "$scene" --adaptive 0.1
expect_exit 2 "cutoff out of range" -- "$SET_MPI" "$scene" --cutoff 2
finish
