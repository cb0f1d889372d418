# Shared helpers of the CLI tests: $1 is the set_mpi binary, $2 the source directory.
set -uo pipefail
SET_MPI=$1
SRC=$2
WORK=$(mktemp -d "${TMPDIR:-/tmp}/set_mpi_cli.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
cd "$WORK"
failures=0

fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
pass() { echo "ok: $*"; }

# expect_exit CODE DESCRIPTION -- command...: runs it, checks the exit code, keeps stderr in err.txt
expect_exit() {
    local want=$1 what=$2
    shift 3
    "$@" >out.txt 2>err.txt
    local got=$?
    if [[ $got -ne $want ]]; then
        fail "$what: exit $got, expected $want; stderr: $(head -c 400 err.txt)"
        return 1
    fi
    pass "$what (exit $got)"
    return 0
}

expect_stderr() {
    local pattern=$1 what=$2
    if grep -q -- "$pattern" err.txt; then pass "$what"; else fail "$what: stderr lacks '$pattern': $(head -c 400 err.txt)"; fi
}

expect_no_files() {
    local what=$1
    local left
    left=$(ls -A | grep -v -E '^(out|err)\.txt$|^input' || true)
    if [[ -z $left ]]; then pass "$what: no output left"; else fail "$what: files left behind: $left"; fi
}

finish() {
    if ((failures)); then echo "$failures failure(s)"; exit 1; fi
    echo "all passed"
    exit 0
}

# --mca pml ob1: the PML Open MPI picks here anyway, named so that it does not try cm first
# (0.2 s a job: docs/results/bench-startup-mpirun.md).
mpirun_cmd() {
    if [[ $(id -u) -eq 0 ]]; then
        export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
    fi
    mpirun --oversubscribe --mca pml ob1 "$@"
}

# same_as_single NAME: NAME.exr, NAME.bin and NAME.json against the single-process run's one.exr,
# one.bin and one.json: bit-identical pixels, the same hit map, the same "rays" statistics.
EXR_EQUAL=$(dirname "$SET_MPI")/exr_equal
same_as_single() {  # NAME: compares NAME.exr, NAME.bin, NAME.json with the single run
    local name=$1
    cmp -s one.bin "$name.bin" && pass "$name: hit map equals single" || fail "$name: hit map differs"
    "$EXR_EQUAL" one.exr "$name.exr" >cmp.txt && pass "$name: pixels bit-identical" \
        || fail "$name: pixels differ: $(cat cmp.txt)"
    python3 - one.json "$name.json" <<'PY' && pass "$name: rays statistics identical" || fail "$name: rays statistics differ"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
sys.exit(0 if a["rays"] == b["rays"] else 1)
PY
}

