#!/usr/bin/env bash
# PARALLEL_SET over mpirun (issue 5): bit-identical pixels, identical hit map and identical
# "rays" statistics against the single-process run, for a subset of the matrix that
# scripts/check/mpi-matrix runs in full: merged np 2, split np 4 and 8, both storage schemes, both
# schedules, the object controller on the host and on its own rank, batch 1, shared memory
# and TCP. Then the end-of-run checks and the statistics' mpi section.
source "$(dirname "$0")/lib.bash"
command -v mpirun >/dev/null || { echo "SKIP: mpirun not found"; exit 77; }
scene=$SRC/tests/data/mount_2.nff
common=(--spd --res 48x48 -q)
expect_exit 0 "single" -- "$SET_MPI" "$scene" "${common[@]}" -o one.exr --hits one.bin --stats one.json

run() {  # NAME NP OPTIONS... (mpirun's own options in MPIARGS)
    local name=$1 np=$2
    shift 2
    expect_exit 0 "$name" -- mpirun_cmd ${MPIARGS:-} -np "$np" "$SET_MPI" "$scene" "${common[@]}" -o "$name.exr" \
        --hits "$name.bin" --stats "$name.json" "$@" && same_as_single "$name"
}

# The default, cached scheme: PUs trace bands with the bricks they were sent.
run merged2 2 --roles merged
run split4 4
run split8-rr 8 --schedule round-robin --au 2
MPIARGS="--mca btl tcp,self" run split8-tcp 8
run merged4-full 4 --roles merged --topology full
# The request scheme (the dissertation's PARALLEL_SET): every ray window asked of the AUs.
run requests-merged2 2 --scheme requests --roles merged
run requests-split4 4 --scheme requests
run split8-interleaved3-rr 8 --scheme requests --au 3 --storage interleaved --k 3 --schedule round-robin --hot-slices 4
run merged8-host-controller-batch1 8 --scheme requests --roles merged --controller host --batch 1 --in-flight 7
run split8-controller-rank 8 --scheme requests --controller rank --au 2
MPIARGS="--mca btl tcp,self" run split4-tcp 4 --scheme requests --window 0.1
run split4-full-k2 4 --scheme requests --topology full --storage interleaved --k 2 --au 2

# The cached scheme asks for no object lists: a few messages a band, none to the AUs.
python3 - split8-rr.json <<'PY' && pass "cached scheme: no object-list requests, few messages" || fail "cached scheme statistics"
import json, sys
s = json.load(open(sys.argv[1]))
m = s["mpi"]
assert m["scheme"] == "cached", m["scheme"]
assert all(r["requests_sent"] == 0 and r["requests_served"] == 0 for r in m["per_rank"]), m["per_rank"]
assert m["messages_per_ray"] < 0.05, m["messages_per_ray"]
pus = [r for r in m["per_rank"] if r["role"] == "PU"]
assert len(pus) == 5 and sum(r["rays"] for r in pus) == s["rays"]["total"], pus
PY

# The statistics name every rank's role, count hops and links, and say which AUs are empty.
python3 - split8-interleaved3-rr.json <<'PY' && pass "mpi statistics filled in" || fail "mpi statistics incomplete"
import json, sys
m = json.load(open(sys.argv[1]))["mpi"]
roles = [r["role"] for r in m["per_rank"]]
assert len(roles) == 8 and roles[0] == "host" and "AU" in roles and "PU" in roles, roles
assert m["messages"] > 0 and m["hops"] >= m["messages"], (m["messages"], m["hops"])
t = json.load(open(sys.argv[1]))["time"]  # the host timed writing the image files
assert 0 < t["output_s"] < t["total_s"] + 60, t
assert all(abs(l["a"] - l["b"]).bit_count() == 1 for l in m["links"]), "a link between non-neighbours"
assert sum(m["hop_histogram"][2:]) > 0, m["hop_histogram"]
assert sum(r["requests_served"] for r in m["per_rank"]) == sum(r["requests_sent"] for r in m["per_rank"])
# --hot-slices 4: the four slices the AUs reported most, hottest first, each on the AU that
# interleaved storage puts it on (slice g on AU (g mod m) k mod m; k 3 over 3 AUs: all on AU 0)
hot = m["slices"]["hottest"]
assert len(hot) == 4 and all(p["candidates"] >= q["candidates"] for p, q in zip(hot, hot[1:])), hot
assert all(h["au"] == (h["slice"] % 3) * 3 % 3 for h in hot), hot
assert 0 < sum(h["share"] for h in hot) <= 1 and m["slices"]["with_candidates"] >= 4, m["slices"]
PY
python3 - split4-full-k2.json <<'PY' && pass "interleaved k=2 over 2 AUs reports its empty AU" || fail "empty AU not reported"
import json, sys
m = json.load(open(sys.argv[1]))["mpi"]
assert m["aus"] == 2 and m["aus_used"] == 1 and m["aus_empty"] == 1, m
assert m["topology"] == "full" and all(r["forwards"] == 0 for r in m["per_rank"]), m["topology"]
PY

# The progress bar under mpirun counts the rays the results carry: its rate is not zero. The
# render is long enough (about 2 s here) for the bar, which waits a second, to be drawn.
mpirun_cmd -np 4 "$SET_MPI" "$scene" --spd --res 1600x1600 --progress -o bar.exr >/dev/null 2>bar.txt
rate=$(tr '\r' '\n' <bar.txt | grep -a 'took' | tail -1 | sed -E 's/.* ([0-9.]+) Mrays\/s.*/\1/')
if [[ -z $rate ]]; then
    fail "no final progress line under mpirun: $(tr '\r' '\n' <bar.txt | tail -c 300)"
elif python3 -c "import sys; sys.exit(0 if float('$rate') > 0 else 1)"; then
    pass "progress bar under mpirun shows $rate Mrays/s"
else
    fail "progress bar under mpirun shows $rate Mrays/s"
fi

# --verify-every under mpirun: the host checks the gathered hit map against brute force.
expect_exit 0 "np 4 --verify-every 7" -- mpirun_cmd -np 4 "$SET_MPI" "$scene" "${common[@]}" -o v.exr \
    --stats v.json --verify-every 7
python3 -c "import json, sys; v = json.load(open('v.json'))['verify']; sys.exit(not (v['differ'] == 0 and v['rays'] == (49 * 49 + 6) // 7))" \
    && pass "np 4 verified 1 eye ray in 7" || fail "np 4 --verify-every statistics"

# Layouts that cannot work: exit 2 with what would.
expect_exit 2 "np 3 (not a power of two)" -- mpirun_cmd -np 3 "$SET_MPI" "$scene" "${common[@]}" -o x.exr
expect_stderr "power of two" "np 3 names the rule"
expect_exit 2 "np 2 split" -- mpirun_cmd -np 2 "$SET_MPI" "$scene" "${common[@]}" -o x.exr
expect_stderr "roles merged" "np 2 split suggests merged roles"
expect_exit 2 "--au 3 of 4" -- mpirun_cmd -np 4 "$SET_MPI" "$scene" "${common[@]}" -o x.exr --au 3
expect_stderr "au 1 to --au 2" "--au too large names the range"
finish
