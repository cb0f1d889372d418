#!/usr/bin/env bash
# scripts/experiments/experiments (issue 6, sections 2-4) as a smoke test: `scaling --quick` and
# `load --quick` (2 scenes at 128x128, np up to 8) write their CSV, PNG plots and Markdown
# report, and every mpirun run is bit-identical to the one-process run; `tables --quick` runs
# every part of the dissertation's tables (two or three configurations each, once) and writes
# tables.md; `variants --quick` runs chapter 8's variants on balls and ec-24 (and the
# intersection tree at np 8); `report` writes README.md over them. About 80 s.
source "$(dirname "$0")/lib.bash"
command -v mpirun >/dev/null || { echo "SKIP: mpirun not found"; exit 77; }
python3 -c "import matplotlib" 2>/dev/null || { echo "SKIP: python3 has no matplotlib (scripts/lib/requirements.txt)"; exit 77; }
[[ -d $SRC/../shared/scenes/spd ]] || { echo "SKIP: $SRC/../shared/scenes/spd not found"; exit 77; }
export SETMPI_BUILD=$(cd "$(dirname "$SET_MPI")" && pwd)  # the binary under test, and its exr_equal

expect_exit 0 "experiments scaling --quick" -- python3 "$SRC/scripts/experiments/experiments" scaling --quick --out-dir "$WORK/x"
expect_exit 0 "experiments load --quick" -- python3 "$SRC/scripts/experiments/experiments" load --quick --out-dir "$WORK/x"
expect_exit 0 "experiments tables --quick" -- python3 "$SRC/scripts/experiments/experiments" tables --quick --out-dir "$WORK/x"
expect_exit 0 "experiments variants --quick" -- python3 "$SRC/scripts/experiments/experiments" variants --quick --out-dir "$WORK/x"

for f in scaling.csv scaling.md scaling-summary.png scaling-balls.png scaling-mount.png \
         load.csv load.md load-balls.png load-balls-requests.png load-tree.png load-tree-requests.png \
         variants.csv variants-tree.csv variants.md variants-8.5.png variants-8.6.png variants-8.8.png; do
    [[ -s $WORK/x/$f ]] && pass "$f written" || fail "$f missing or empty"
done

# Every row of both CSVs: the one-process reference or identical to it; and as many runs as
# the quick designs have (scaling: 2 scenes x (1 + 3 np x 2 transports); load: 2 x 10).
python3 - "$WORK/x/scaling.csv" 14 "$WORK/x/load.csv" 20 <<'PY' && pass "all runs identical, counts as designed" || fail "CSV check"
import csv, sys
for path, want in zip(sys.argv[1::2], sys.argv[2::2]):
    rows = list(csv.DictReader(open(path)))
    assert len(rows) == int(want), (path, len(rows), want)
    bad = [r for r in rows if r["check"] not in ("identical", "reference")]
    assert not bad, (path, [(r["scene"], r["np"], r["check"]) for r in bad])
    assert all(float(r["trace_s"]) > 0 for r in rows), path
m = [r for r in csv.DictReader(open(sys.argv[1])) if r["np"] == "8"]
assert all(r["model_d7_s"] and float(r["model_d1_s"]) > float(r["model_d7_s"]) for r in m), "model columns"
l = list(csv.DictReader(open(sys.argv[3])))
assert any(r["aus_empty"] == "2" for r in l), "k=3 over 3 AUs should leave 2 empty"
PY
grep -q "bit-identical" "$WORK/x/scaling.md" && grep -q "## Reading and recommendation" "$WORK/x/load.md" \
    && pass "reports written" || fail "reports incomplete"
# hot slices: named in every load run, the same shares whatever the storage
python3 - "$WORK/x/load.md" <<'PY' && pass "load.md: hot slices, the same in every run" || fail "load.md: hot slices"
import sys
t = open(sys.argv[1]).read()
s = t[t.index("## Hot slices"):t.index("## Plots")]
rows = [l for l in s.splitlines() if l.startswith("| balls") or l.startswith("| tree")]
assert len(rows) == 2 and all(l.rstrip().endswith("| yes |") for l in rows), rows
PY
# every part of the tables report, and the checks that must hold even in the quick runs
python3 - "$WORK/x/tables.md" <<'PY' && pass "tables.md: every part, Theorem 4 holds, Theorem 1's counts" || fail "tables.md"
import sys
t = open(sys.argv[1]).read()
for h in ["## Table 1:", "## Tables 2 and 3:", "## Table 4:", "## Tables 5 and 6:", "## Table 7:", "## Table 8:",
          "## Table 9:", "## Table 10:", "## Theorem 4:", "## Theorem 1 "]:
    assert h in t, h
assert t.count("**Reading.**") == 10, t.count("**Reading.**")
th4 = t[t.index("## Theorem 4:"):t.index("## Theorem 1 ")]
assert "| yes | yes |" in th4 and "**NO**" not in th4, "Theorem 4"
assert "its counts are equal to numpy's" in t, "set_mpi's cubical tests = the rays meeting the cube"
PY
# chapter 8's variants: every run identical to its reference, a section with a reading for each
# of 8.5, 8.6, 8.8 and Lemma 38, and the intersection tree shared windows where L is 0
python3 - "$WORK/x" <<'PY' && pass "variants: every run identical, every section read" || fail "variants"
import csv, os, sys
d = sys.argv[1]
for f in ("variants.csv", "variants-tree.csv"):
    rows = list(csv.DictReader(open(os.path.join(d, f))))
    assert rows and all(r["check"] in ("identical", "reference") for r in rows), f
tree = list(csv.DictReader(open(os.path.join(d, "variants-tree.csv"))))
assert all(int(r["tree_jobs"]) > 0 for r in tree if r["l"] == "0"), "L 0 shares every window"
t = open(os.path.join(d, "variants.md")).read()
for h in ["## 8.5:", "## 8.6:", "## 8.8:", "## 8.7.1: Lemma 38"]:
    assert h in t, h
assert t.count("**Reading.**") == 4, t.count("**Reading.**")
PY
# the report over what the quick parts left: every part that ran, its plots and readings, and
# the one that did not (peers, which needs Embree) named as not run
expect_exit 0 "experiments report" -- python3 "$SRC/scripts/experiments/experiments" report --out-dir "$WORK/x"
python3 - "$WORK/x/README.md" <<'PY' && pass "README.md: the parts, plots, readings, what was not run" || fail "README.md"
import os, re, sys
t = open(sys.argv[1]).read()
for h in ["## The dissertation's tables, rerun", "## Scaling on the emulated hypercube",
          "## Load distribution over the AUs", "## Chapter 8's variants, built and measured", "## Not run"]:
    assert h in t, h
assert "peers.md" in t[t.index("## Not run"):], "peers not run"
assert t.count("### What it shows") == 4, t.count("### What it shows")
assert "- **Table 7:" in t and "- **Theorem 1 " in t, "the tables' readings"
images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", t)
assert images and all(os.path.exists(os.path.join(os.path.dirname(sys.argv[1]), p)) for p in images), images
PY
finish
