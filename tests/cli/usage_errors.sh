#!/usr/bin/env bash
# Bad command lines and bad scenes: one clear line, exit 2, no output file left behind.
source "$(dirname "$0")/lib.bash"
scene=$SRC/tests/data/tetra_1.nff

expect_exit 0 "--help" -- "$SET_MPI" --help && {
    for opt in --accel --octree-height --octree-bucket --mode --hits --stats --res --spd \
               --from --at --up --angle --light --max-memory --threads --seed --cells \
               --walk --marking --roles --au --storage --k --schedule --controller --topology \
               --batch --in-flight --cache-cells --timeout --fault --backoff --sched-policy --model; do
        grep -q -- "$opt" out.txt || fail "--help does not list $opt"
    done
    grep -q "\[set\]" out.txt || fail "--help does not show the default of --accel"
}
expect_exit 0 "--version" -- "$SET_MPI" --version && grep -q "set_mpi" out.txt || fail "--version text"
# The commit is read at build time, not when CMake configured: it is the source tree's HEAD
# (a binary older than the last commit fails here: rebuild before testing).
if head=$(git -C "$SRC" rev-parse --short HEAD 2>/dev/null); then
    grep -q "commit $head" out.txt && pass "--version names HEAD ($head)" \
        || fail "--version names another commit than HEAD $head: $(head -1 out.txt)"
fi
# Without a launcher the process is one rank and never starts MPI: a broken MPI setting that
# would make MPI_Init fail does not stop a single-process render.
expect_exit 0 "single process without MPI" -- env -u OMPI_COMM_WORLD_SIZE -u PMIX_RANK -u PMI_RANK \
    -u PMI_SIZE OMPI_MCA_pml=no-such-component "$SET_MPI" "$scene" --res 8x8 -q -o nompi.exr
rm -f nompi.exr nompi.png

expect_exit 2 "unknown option" -- "$SET_MPI" "$scene" --frobnicate
expect_stderr "unknown option --frobnicate" "unknown option named"
expect_no_files "unknown option"

expect_exit 2 "no scene" -- "$SET_MPI"
expect_exit 2 "bad accel" -- "$SET_MPI" "$scene" --accel kdtree
expect_stderr "--accel" "bad accel names the option"
expect_exit 2 "NaN angle" -- "$SET_MPI" "$scene" --angle nan
expect_exit 2 "bad resolution" -- "$SET_MPI" "$scene" --res 0x10
expect_exit 2 "missing value" -- "$SET_MPI" "$scene" --res
expect_exit 2 "hits without primary" -- "$SET_MPI" "$scene" --hits h.bin
expect_exit 2 "bad marking" -- "$SET_MPI" "$scene" --marking spheres
expect_stderr "--marking" "bad marking names the option"
expect_exit 2 "new marking with the slice walk" -- "$SET_MPI" "$scene" --marking new --walk slices
expect_stderr "--walk bricks" "says what would work"
expect_exit 2 "bad walk" -- "$SET_MPI" "$scene" --walk diagonal
expect_exit 2 "missing reference" -- "$SET_MPI" "$scene" --reference none.exr
expect_stderr "none.exr" "missing reference named"
expect_exit 2 "reference with primary" -- "$SET_MPI" "$scene" --mode primary --reference r.exr
expect_exit 2 "up parallel to view" -- "$SET_MPI" "$scene" --up 0,0,1 --from 0,0,5 --at 0,0,0
# The distributed options, checked even in one process.
expect_exit 2 "bad storage" -- "$SET_MPI" "$scene" --storage striped
expect_stderr "consecutive or interleaved" "bad storage says what is expected"
expect_exit 2 "k 0" -- "$SET_MPI" "$scene" --k 0
expect_exit 2 "bad fault" -- "$SET_MPI" "$scene" --fault kill:3
expect_stderr "kill:R:N" "bad fault names the form"
expect_exit 2 "backoff max below min" -- "$SET_MPI" "$scene" --backoff 50,10
expect_exit 2 "bad scheduling policy" -- "$SET_MPI" "$scene" --sched-policy fifo
expect_stderr "batch or normal" "a bad policy names the choices"
expect_exit 2 "model here without costs" -- "$SET_MPI" "$scene" --model here
expect_stderr "model-costs" "model here names what it needs"
expect_exit 2 "negative model cost" -- "$SET_MPI" "$scene" --model here --model-costs 1,1,1,-1,1,1,1
expect_exit 2 "ten model costs" -- "$SET_MPI" "$scene" --model here --model-costs 1,1,1,1,1,1,1,1,1,1
expect_stderr "7 to 9 comma-separated numbers" "ten model costs: says how many"
expect_exit 2 "contention exponent over 2" -- "$SET_MPI" "$scene" --model here --model-costs 1,1,1,1,1,1,1,1,3
expect_stderr "exponent E of at most 2" "a large contention exponent: says the bound"
expect_exit 2 "NaN timeout" -- "$SET_MPI" "$scene" --timeout nan
expect_no_files "bad values"

expect_exit 2 "missing scene file" -- "$SET_MPI" does-not-exist.nff
expect_stderr "does-not-exist.nff" "missing file named"
# The file as a whole is at fault: no line number (there used to be a ":0:").
expect_stderr "does-not-exist.nff: cannot open: No such file" "missing file: no line named"

printf 'v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution 8 8\ns 0 0 0 nan\n' > input_bad.nff
expect_exit 2 "NaN radius" -- "$SET_MPI" input_bad.nff
expect_stderr "input_bad.nff:8" "NaN radius names file and line"
expect_no_files "NaN radius"

printf 'v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution 8 8\np 3\n0 0 0\n1 0\n' > input_trunc.nff
expect_exit 2 "truncated polygon" -- "$SET_MPI" input_trunc.nff
expect_stderr "input_trunc.nff:" "truncated names the file"
expect_no_files "truncated polygon"

expect_exit 2 "memory guard" -- "$SET_MPI" "$scene" --max-memory 1M --res 4096x4096
expect_stderr "max-memory" "memory guard says what to change"
expect_no_files "memory guard"

finish
