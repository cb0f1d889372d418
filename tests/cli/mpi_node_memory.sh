#!/usr/bin/env bash
# --node-memory (issue 17): a node too small for an AU's share stops the run with exit 2,
# naming how many AUs it needs; a PU too small for SET's bricks keeps the boxes it uses,
# evicts the least recently used, asks the AUs for the rest, and the image stays bit-identical.
source "$(dirname "$0")/lib.bash"
command -v mpirun >/dev/null || { echo "SKIP: mpirun not found"; exit 77; }
scene=$SRC/tests/data/mount_2.nff
common=(--spd --res 48x48 -q)
expect_exit 0 "single" -- "$SET_MPI" "$scene" "${common[@]}" -o one.exr --hits one.bin --stats one.json

# The sizes to choose limits from: the bricks a PU keeps whole (cached) and the AUs' shares
# (three AUs of the request scheme).
expect_exit 0 "cached, no limit" -- mpirun_cmd -np 8 "$SET_MPI" "$scene" "${common[@]}" -o c.exr --stats c.json
expect_exit 0 "requests, 3 AUs" -- mpirun_cmd -np 8 "$SET_MPI" "$scene" "${common[@]}" -o r.exr \
    --scheme requests --au 3 --stats r.json
read -r kept au <<<"$(python3 - c.json r.json <<'PY'
import json, sys
c, r = (json.load(open(p))["mpi"]["node_memory"] for p in sys.argv[1:3])
print(c["pu_kept_bytes_max"], r["au_bytes_max"])
PY
)"
((kept > 0 && au > 0)) && pass "kept $kept bytes on a PU, at most $au on an AU" || fail "sizes missing: $kept $au"

# Too small for any AU: exit 2, on every rank, with the count of AUs it would take.
expect_exit 2 "1K node" -- mpirun_cmd -np 4 "$SET_MPI" "$scene" "${common[@]}" -o x.exr --node-memory 1K
expect_stderr "needs at least" "1K node: says how many AUs"
expect_stderr "rank 1" "1K node: names the AU"
[[ ! -e x.exr ]] && pass "1K node: no image" || fail "1K node: an image was left"

# Large enough for the AUs' shares, too small for the bricks: the PUs cache boxes and evict.
limit=$(( au + au / 16 ))  # the cache of the request scheme needs some 15% over the shares
if ((limit < kept)); then
    # Not quiet: the host says at the start what the limit changes.
    expect_exit 0 "node of $limit bytes" -- mpirun_cmd -np 8 "$SET_MPI" "$scene" --spd --res 48x48 \
        -o m.exr --hits m.bin --stats m.json --au 3 --node-memory "$limit" --no-progress
    expect_stderr "do not fit a PU" "says the bricks do not fit"
    same_as_single m
    python3 - m.json "$limit" <<'PY' && pass "limited: misses, evictions and the budget reported" || fail "limited: statistics"
import json, sys
mpi = json.load(open(sys.argv[1]))["mpi"]
limit = int(sys.argv[2])
assert mpi["scheme"] == "requests" and mpi["cache"]["budget_bytes"] == limit, mpi["cache"]
assert mpi["cache"]["misses"] > 0 and mpi["cache"]["evictions"] > 0, mpi["cache"]
nm = mpi["node_memory"]
assert nm["limit_bytes"] == limit and nm["pu_cache_peak_bytes_max"] <= limit, nm
assert nm["au_bytes_max"] <= limit, nm
PY
else
    fail "no limit between the AUs' shares ($au) and the bricks ($kept)"
fi
# Merged roles: a rank's AU part gets half the node, and the refusal says so.
expect_exit 2 "merged, 2K node" -- mpirun_cmd -np 2 "$SET_MPI" "$scene" "${common[@]}" -o x.exr \
    --roles merged --node-memory 2K
expect_stderr "a merged rank leaves its AU" "merged: the AU's half named"
finish
