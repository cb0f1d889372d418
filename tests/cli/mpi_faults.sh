#!/usr/bin/env bash
# A distributed run that loses a rank ends, within 30 s, with a non-zero exit, naming the rank
# and its role, and leaves no image: a rank killed (--fault kill:R:N: SIGKILL right after its
# N-th point-to-point send) is named by mpirun, its role by the host's role map; a rank that
# stops answering (--fault hang:R:N) trips the watchdog of the ranks waiting on it.
source "$(dirname "$0")/lib.bash"
command -v mpirun >/dev/null || { echo "SKIP: mpirun not found"; exit 77; }
scene=$SRC/tests/data/mount_2.nff

faulty() {  # WHAT PATTERN... -- options: runs np 8, checks exit, time, output
    local what=$1
    shift
    local patterns=()
    while [[ $1 != -- ]]; do patterns+=("$1"); shift; done
    shift
    local t0=$SECONDS
    mpirun_cmd -np 8 "$SET_MPI" "$scene" --spd --res 64x64 --no-progress -o out.exr "$@" >log.txt 2>&1
    local code=$? elapsed=$((SECONDS - t0))
    ((code != 0)) && pass "$what: exit $code" || fail "$what: exit 0"
    ((elapsed < 30)) && pass "$what: ended in ${elapsed} s" || fail "$what: took ${elapsed} s"
    for p in "${patterns[@]}"; do
        grep -Eq -- "$p" log.txt && pass "$what: output names '$p'" || fail "$what: output lacks '$p': $(head -c 600 log.txt)"
    done
    [[ ! -e out.exr && ! -e out.png ]] && pass "$what: no image left" || fail "$what: an image was left"
    rm -f log.txt
}

# Rank 3 is a PU, rank 1 an AU in the default layout of 8 ranks.
# The cached scheme: a PU's sends are its requests for bands and its results.
faulty "cached: PU killed" "rank 3 .*(signal 9|Killed)" "3 PU" -- --fault kill:3:1
# Whoever waits longest names rank 3: the host waiting for its results, or a PU whose requests for
# bands rank 3 forwards (7 reaches the host through 3).
faulty "cached: PU hangs" "watchdog" "(results from |via ).*3 \(PU\)" -- --fault hang:3:1 --timeout 3
# The host stops answering: the PUs waiting for bands name it.
faulty "cached: host hangs" "watchdog" "bands from 0 \(host\)" -- --fault hang:0:2 --timeout 3
# The request scheme: the AUs answer object-list requests all through the run.
faulty "requests: PU killed" "rank 3 .*(signal 9|Killed)" "3 PU" -- --scheme requests --fault kill:3:5
faulty "requests: AU killed" "rank 1 .*(signal 9|Killed)" "1 AU" -- --scheme requests --fault kill:1:2
faulty "requests: AU hangs" "watchdog" "1 \(AU\)" -- --scheme requests --fault hang:1:3 --timeout 3
# A PU that forwards hangs: rank 7 waits on AU 1, whose lists come through 3 (e-cube 1, 3, 7).
faulty "requests: forwarding PU hangs" "watchdog" "1 \(AU\) via 3 \(PU\)" -- --scheme requests --fault hang:3:20 --timeout 5
finish
