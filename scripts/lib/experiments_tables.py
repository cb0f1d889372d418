"""`scripts/experiments/experiments tables`: the dissertation's Tables 1-10 (chapter 7) rerun on the scenes of
scripts/experiments/gen-scenes, Theorem 4 checked on the SPD scenes and Theorem 1 by Monte Carlo, with the
dissertation's own numbers printed beside ours.

Definitions (7.2): iAtt = ray-object tests performed, iAvd = tests skipped by the mailbox array
(5.5.2), iTot = iAtt + iAvd, iAvd% = iAvd / iTot, O/R = iAtt / rays, filter ratio = objects x rays
/ iAtt (7.2 says "percentage", but its tables print the plain ratio: Table 7's values equal
24 / O/R), hit ratio = hits / iTot (7.2) or hits / iAtt (7.11); we print both. Rays are all rays
traced (eye + shadow): the dissertation's 50,509 rays for EC-24 at 256 x 160 = 40,960 pixels are
eye plus shadow rays, so we run `--mode shade` (Theorem 4 alone: `--mode primary`, nearest hits).

usage: scripts/experiments/experiments tables [--quick] [--only t1,t23,t4,t56,t7,t8,t9,t10,th4,th1]
                                  [--repeat 3] [--out-dir docs/results/experiments]
  --quick  a smoke check: two or three configurations of every part, each run once (seconds);
           it writes tables.md like a full run, so give it another --out-dir
needs: build/set_mpi, numpy (scripts/lib/requirements.txt), /work/shared/scenes/spd for Theorem 4
"""
import hashlib
import math
import os
import shlex
import subprocess
import sys
import tempfile
import time

import results_header
import setmpi_run as sr

# The dissertation's numbers, as read from the OCR text (/work/shared/docs/set-dissertation.txt).
# Table 7 (7.11): EC-24, cells per slice; empty %, iAvd %, filter ratio, hit ratio %, O/R,
# iAtt (millions), iTime (minutes.seconds on a VAX-11/780).
T7 = {8: (35.84, 30.50, 3.79, 5.43, 6.32, .45, "13.31"),
      16: (31.88, 28.17, 7.26, 10.41, 3.30, .23, "10.49"),
      24: (27.99, 27.04, 8.26, 11.83, 2.90, .20, "9.42"),
      32: (27.44, 26.21, 9.94, 14.24, 2.41, .16, "8.59")}
# Table 9 (7.14): image, cells; tBytes (millions), actual planes, duplicate planes, total planes.
T9 = [("image-x", 16, .1172, 11, 7, 18), ("image-x", 64, 1.2577, 11, 7, 18),
      ("ec-24", 24, .4303, 21, 123, 144), ("ec-96", 24, .9340, 45, 531, 576),
      ("ec-384", 16, 1.40, 123, 2181, 2304), ("ec-450", 8, 1.4793, 335, 2365, 2700)]
# Table 10 (7.16): EC-24 and EC-96 at 24 x 24 cells; per marking the rows below.
T10_ROWS = ["Empty cells %", "iAtt (millions)", "iAvd (millions)", "iTot (millions)", "Filter ratio",
            "Hit ratio %", "Objects per ray", "iTime (min.sec)", "tBytes (millions)"]
T10 = {"new": {"ec-24": (28, .141, .139, .281, 8.56, 12.27, 2.8, "9.44", .43),
               "ec-96": (47, .203, .296, .500, 24.84, 7.00, 3.8, "13.35", .93)},
       "cubical": {"ec-24": (28, .201, .054, .201, 8.26, 11.83, 2.90, "9.54", .43),
                   "ec-96": (46, .213, .091, .304, 23.71, 6.69, 4.04, "14.22", .93)}}


def minsec(s):
    """'13.31' (minutes.seconds) -> seconds."""
    m, sec = s.split(".")
    return int(m) * 60 + int(sec)


def hits(st):
    return sum(k.get("test_hits", 0) for k in st["per_kind"].values())


def derived(st):
    i = st["intersections"]
    rays = st["rays"]["total"]
    n = sum(v for k, v in st["primitives"].items() if k != "degenerate_left_out")
    h = hits(st)
    return dict(rays=rays, att=i["attempted"], avd=i["avoided"], tot=i["total"], hits=h,
                avd_pct=100.0 * i["avoided"] / i["total"] if i["total"] else 0.0,
                opr=i["attempted"] / rays, filt=n * rays / i["attempted"] if i["attempted"] else 0.0,
                hit_tot=100.0 * h / i["total"] if i["total"] else 0.0,
                hit_att=100.0 * h / i["attempted"] if i["attempted"] else 0.0,
                empty=st["empty_cells_pct"], t=st["time"]["trace_s"], bytes=st["bytes"],
                sx=st["slices"]["x"], sy=st["slices"]["y"], sz=st["slices"]["z"],
                dup=st["slices"]["duplicates_removed"], cells=st["cells"], n=n,
                eye_hits=st["rays"]["primary_hit"],
                steps=sum(k.get("steps", 0) for k in st["per_kind"].values()),
                blank_jumps=sum(k.get("blank_jumps", 0) for k in st["per_kind"].values()),
                nodes=st.get("structure", {}).get("octree_nodes", 0),
                refs=st.get("structure", {}).get("octree_references", 0))


class Runner:
    def __init__(self, tmp, scenes, repeat):
        self.tmp, self.scenes, self.repeat, self.n, self.cmds = tmp, scenes, repeat, 0, []

    def run(self, scene, *opts, mode="shade", path=None, hits=False, repeat=None):
        """Runs set_mpi `repeat` times; the counts of the first, the smallest trace time. `scene`
        names a file of the scenes folder unless `path` is given; `hits`: also a hit map, whose
        SHA-1 goes into the result."""
        stats_path = os.path.join(self.tmp, "s.json")
        hits_path = os.path.join(self.tmp, "h.bin")
        path = path or os.path.join(self.scenes, scene + ".nff")
        shown = os.path.relpath(path, sr.ROOT) if path.startswith(sr.SHARED) else scene + ".nff"
        cmd = [sr.BINARY, path, "--mode", mode, "-o", os.path.join(self.tmp, "o.exr"), "--stats", stats_path,
               "-q", *(["--hits", hits_path] if hits else []), *opts]
        self.cmds.append(" ".join(shlex.quote(x) for x in ["build/set_mpi", shown, "--mode", mode, *opts]))
        best = None
        for _ in range(repeat or self.repeat):
            st, err = sr.run(cmd, stats_path, 300)
            if st is None:
                raise SystemExit(f"set_mpi failed on {scene} {' '.join(opts)}: {err}")
            self.n += 1
            d = derived(st)
            if hits:
                with open(hits_path, "rb") as f:
                    d["hits_sha"] = hashlib.sha1(f.read()).hexdigest()
            if best is None:
                best = d
            else:
                for k in ("att", "avd", "rays", "hits"):
                    if d[k] != best[k]:
                        raise SystemExit(f"{scene} {' '.join(opts)}: counts differ between repeats")
                best["t"] = min(best["t"], d["t"])
        print(f"  {scene} {' '.join(opts)}: iAtt {best['att']}, trace {best['t']:.4f} s", flush=True)
        return best


SET_OPTS = ["--walk", "slices", "--cell-size", "count"]
# --marking new needs the brick walk (the slice walk's slices hold whole cubical extents)
BRICK_OPTS = ["--walk", "bricks", "--cell-size", "count"]


def table7(r, quick):
    rows = {c: r.run("ec-24", *SET_OPTS, "--cells", f"{c}x{c}") for c in ((8, 32) if quick else T7)}
    t0, d0 = rows[8]["t"], minsec(T7[8][6])
    out = ["## Table 7: variation of iTime with the cell size, EC-24", "",
           f"`build/set_mpi ec-24.nff --mode shade {' '.join(SET_OPTS)} --cells NxN` (the slice walk of "
           "5.4.3 with the blank-volume bypass, cubical marking: the prototype's set-up). Each cell: "
           "**dissertation** / ours. Time: the dissertation's VAX minutes.seconds and ours in ms, each "
           "also relative to its own 8 by 8 run.", "",
           "| cells | empty cells % | iAvd % | filter ratio | hit ratio % (hits/iTot, 7.2) | "
           "hit ratio % (hits/iAtt, 7.11) | objects per ray | iAtt (thousands) | rays (implied / ours) | "
           "time (VAX / ours ms) | time / 8x8 |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for c, d in rows.items():
        emp, avd, filt, hit, opr, att, itime = T7[c]
        out.append(f"| {c} by {c} | **{emp:.2f}** / {d['empty']:.2f} | **{avd:.2f}** / {d['avd_pct']:.2f} | "
                   f"**{filt:.2f}** / {d['filt']:.2f} | **{hit:.2f}**? / {d['hit_tot']:.2f} | "
                   f"**{hit:.2f}**? / {d['hit_att']:.2f} | **{opr:.2f}** / {d['opr']:.3f} | "
                   f"**{att * 1000:.0f}** / {d['att'] / 1000:.1f} | **{att * 1e6 / opr:,.0f}** / {d['rays']:,} | "
                   f"**{itime}** / {d['t'] * 1000:.2f} | **{minsec(itime) / d0:.2f}** / {d['t'] / t0:.2f} |")
    imp_hits_att = [T7[c][3] / 100 * T7[c][5] * 1e6 for c in T7]
    imp_hits_tot = [T7[c][3] / 100 * T7[c][5] * 1e6 / (1 - T7[c][1] / 100) for c in T7]
    consist = [abs(24 / T7[c][4] - T7[c][2]) for c in T7]
    out += ["", "Checks on the dissertation's own columns: filter ratio - 24 / (objects per ray) = "
            + ", ".join(f"{x:+.2f}" for x in [T7[c][2] - 24 / T7[c][4] for c in T7])
            + f" (largest |difference| {max(consist):.2f}: the filter ratio is a plain ratio, not a %); "
            "iAtt / (objects per ray) = " + ", ".join(f"{T7[c][5] * 1e6 / T7[c][4]:,.0f}" for c in T7)
            + " rays, not the 50,509 stated in 7.11 (iAtt has two significant digits, so +-2-3% each); "
            "hits implied if hit ratio = hits / iAtt: " + ", ".join(f"{x:,.0f}" for x in imp_hits_att)
            + "; if hits / iTot (iTot = iAtt / (1 - iAvd%)): " + ", ".join(f"{x:,.0f}" for x in imp_hits_tot)
            + f". Ours: {rows[8]['hits']:,} hits at every cell count "
            f"({rows[8]['eye_hits']:,} eye rays hit; shadow rays of a closed sphere of triangles never do).", ""]
    return out, rows


def table9(r, quick):
    rows = [(name, c, r.run(name, *SET_OPTS, "--cells", f"{c}x{c}")) for name, c, *_ in T9[:3 if quick else None]]
    out = ["## Table 9: memory estimates of SET", "",
           f"`build/set_mpi SCENE.nff --mode shade {' '.join(SET_OPTS)} --cells NxN` with the dissertation's "
           "cell counts per image. Each cell: **dissertation** / ours. Planes: the six extent planes of every "
           "triangle (two per axis); actual = distinct planes kept (ours: slices x + y + z), duplicate = "
           "removed by the sort, total = 6 x triangles. Bytes: ours is the `bytes` of the statistics (the "
           "slices, cells and object lists as stored), the dissertation's tBytes the maximum during "
           "preprocessing.", "",
           "| image | cells | tBytes (millions) | actual planes (ours x+y+z) | duplicate planes | total planes |",
           "|---|---|---|---|---|---|"]
    for (name, c, d), (_, _, tb, act, dup, tot) in zip(rows, T9):
        ours_act = d["sx"] + d["sy"] + d["sz"]
        out.append(f"| {name.upper().replace('-', '_' if name == 'image-x' else '-')} | {c} by {c} | "
                   f"**{tb:.4f}** / {d['bytes'] / 1e6:.4f} | **{act}** / {ours_act} "
                   f"({d['sx']}+{d['sy']}+{d['sz']}) | **{dup}** / {d['dup']} | **{tot}** / "
                   f"{ours_act + d['dup']} (6 x {d['n']} = {6 * d['n']}) |")
    out.append("")
    return out, rows


def table10(r, quick):
    rows = {m: {s: r.run(s, *BRICK_OPTS, "--cells", "24x24", "--marking", m) for s in ("ec-24", "ec-96")}
            for m in ("new", "cubical")}
    out = ["## Table 10: old (cubical) against new marking (7.16)", "",
           f"`build/set_mpi SCENE.nff --mode shade {' '.join(BRICK_OPTS)} --cells 24x24 --marking new|cubical` "
           "on EC-24 and EC-96 (the two images of Table 10: 24 and 96 triangles, 24 by 24 cells). Each cell: "
           "**dissertation** / ours. Both markings with the brick walk: set_mpi refuses `--marking new` with "
           "`--walk slices`, whose slices hold whole cubical extents, so this table is not on Table 7's walk.", "",
           "| | EC-24 new | EC-24 old (cubical) | EC-96 new | EC-96 old (cubical) |", "|---|---|---|---|---|"]

    def ours(d, i):
        return [f"{d['empty']:.1f}", f"{d['att'] / 1e6:.4f}", f"{d['avd'] / 1e6:.4f}", f"{d['tot'] / 1e6:.4f}",
                f"{d['filt']:.2f}", f"{d['hit_tot']:.2f} (hits/iTot); {d['hit_att']:.2f} (hits/iAtt)",
                f"{d['opr']:.3f}", f"{d['t'] * 1000:.2f} ms", f"{d['bytes'] / 1e6:.4f}"][i]

    for i, label in enumerate(T10_ROWS):
        cells = []
        for s in ("ec-24", "ec-96"):
            for m in ("new", "cubical"):
                cells.append(f"**{T10[m][s][i]}** / {ours(rows[m][s], i)}")
        out.append(f"| {label} | " + " | ".join(cells) + " |")
    out.append("")
    return out, rows


def reading7(rows):
    d8, d32 = rows[8], rows[max(rows)]
    same = len({(d["att"], d["avd"]) for d in rows.values()}) == 1
    return [f"**Reading.** Ours disagrees in trend and in level. "
            + (f"Our iAtt, iAvd and hits are the same at every cell count ({d8['att']:,} tests, {d8['avd']:,} "
               f"avoided): with our slice walk the cell count does not change which objects a ray tests (we "
               f"checked the brick walk too: also the same at 8 by 8 and 32 by 32, 46,920 tests), so the filter "
               f"ratio, hit ratio and objects per ray are flat where the dissertation's improve 2.6 times from 8 "
               f"by 8 to 32 by 32; the reason is the face test: our walk tests an object only where the ray "
               f"crosses its extent's face rectangle (within the point tolerance; `SliceEntry` keeps the "
               f"rectangle), so the cells only make the lookup faster and never change which objects are "
               f"tested, whereas the prototype tested every object listed in the cell the ray crossed, so "
               f"finer cells filtered more. Theorem 4's direction holds trivially for us (equal, never "
               f"more; see the Theorem 4 section for the SPD scenes). "
               if same else f"Objects per ray go from {d8['opr']:.3f} to {d32['opr']:.3f}. ")
            + f"Our empty cells rise with the cell count ({d8['empty']:.1f}% to {d32['empty']:.1f}%) where the "
            f"dissertation's fall (35.84% to 27.44%); the text does not say over which area its cells lie. Our "
            f"level of objects per ray ({d8['opr']:.2f}) is 2.6-7 times below the dissertation's ({40960 - d8['eye_hits']:,} of "
            f"the 40,960 eye rays miss the sphere); our iAvd % ({d8['avd_pct']:.1f}) is "
            f"above its 26-31%. Our trace time is noise at this size (milliseconds, "
            f"{d32['t'] / d8['t']:.2f} of 8 by 8 at 32 by 32), against the dissertation's 0.66. "
            f"On the dissertation's own columns: the implied hit counts above are nearly constant across cell "
            f"counts only under hits / iAtt (7.11's wording), so Table 7 very likely prints hits / iAtt, not 7.2's "
            f"hits / iTot; the filter ratio is 24 / (objects per ray) to within 0.02, a ratio not a percentage; "
            f"iAtt / (objects per ray) gives 66-71 thousand rays, not the 50,509 stated (ours: {d8['rays']:,}, "
            f"40,960 eye + {d8['rays'] - 40960:,} shadow). 7.11's prose quotes the hit ratio as 6.3% to 14.3%, "
            f"the table 5.43 to 14.24 (6.3 is Table 6's octree value at height 4: the prose may mix the tables).",
            ""]


def reading9(rows):
    parts = []
    for (n, c, d), t in zip(rows, T9):
        act = d["sx"] + d["sy"] + d["sz"]
        parts.append(f"{n} {act}+{d['dup']} (dissertation {t[3]}+{t[4]})")
    ix = [d for n, c, d in rows if n == "image-x"]
    return [f"**Reading.** Actual + duplicate planes, ours against the dissertation's: " + "; ".join(parts)
            + ". Totals agree exactly (6 per triangle); the split does not: we keep more distinct planes, by 2 on "
            "IMAGE_X and 3 on EC-24 but by 31-149 on EC-96/384/450. Part of it is how we count: set_mpi keeps "
            "a lower and an upper extent plane at the same coordinate apart (counting (coordinate, lower or "
            "upper) pairs gives its numbers exactly, docs/dissertation-scenes.md), and our scenes' own distinct "
            "coordinates are 11 / 15 / 41 / 139 / 238 against the dissertation's 11 / 21 / 45 / 123 / 335: the "
            "rest is the scenes (scripts/experiments/gen-scenes rebuilds them from the prose; the EC cube's orientation and "
            "EC-450's subdivision are guesses, and no exact construction we tried gives 21 / 45 / 123); whether "
            "the dissertation counts the bounding box's planes "
            "is not said. Bytes are not comparable in level (our `bytes` is the structure as stored, theirs "
            "the maximum during preprocessing, in 1980s record layouts); the growth with the cell count is: "
            f"IMAGE_X 16 by 16 to 64 by 64 grows ours x{ix[1]['bytes'] / ix[0]['bytes']:.1f}, theirs "
            f"x{1.2577 / .1172:.1f}. OCR: Table 9's digits read cleanly and in each row actual + duplicate = "
            "total, so we trust them.", ""]


def reading10(rows):
    n24, c24, n96, c96 = (rows["new"]["ec-24"], rows["cubical"]["ec-24"], rows["new"]["ec-96"],
                          rows["cubical"]["ec-96"])
    return [f"**Reading.** Direction as in the dissertation: the new marking tests fewer objects (iAtt EC-24 "
            f"{n24['att']:,} against {c24['att']:,} cubical, EC-96 {n96['att']:,} against {c96['att']:,}) and "
            f"avoids more (iAvd {n24['avd']:,} against {c24['avd']:,}; {n96['avd']:,} against {c96['avd']:,}): "
            f"a triangle marked on several boxes' faces is met repeatedly along a ray and the mailbox catches "
            f"it, the effect 7.16 describes. Our gain is larger than the dissertation's (our iAtt ratio new / old "
            f"{n24['att'] / c24['att']:.2f} and {n96['att'] / c96['att']:.2f}; theirs .141/.147 = 0.96 and "
            f".203/.213 = 0.95). Empty cells: ours {n24['empty']:.1f}% / {c24['empty']:.1f}% (EC-24), "
            f"{n96['empty']:.1f}% / {c96['empty']:.1f}% (EC-96) against their 28/28 and 47/46. Time ratio new / "
            f"old: ours {n24['t'] / c24['t']:.2f} and {n96['t'] / c96['t']:.2f} (milliseconds, noisy), theirs "
            f"{minsec('9.44') / minsec('9.54'):.2f} and {minsec('13.35') / minsec('14.22'):.2f}. Our table uses "
            f"the brick walk (the slice walk cannot take the new marking), so its cubical column is not Table "
            f"7's run. Uncertain digits: the old EC-24 column's iAtt .201 cannot be right: it equals that "
            f"column's tInt, and iAtt + iAvd = .201 needs iAtt = .147, which the column's filter ratio 8.26 "
            f"(24 x 50,509 / 8.26 = .147 million) and O/R 2.90 confirm; Table 7 prints .20 for what should be "
            f"the same run, so the dissertation itself is inconsistent there. iBytes .43 / .93 are equal for the "
            f"two markings in the text; ours differ (the new marking stores more references).", ""]


# ---------------------------------------------------------------------------------------------
# Tables 1-6 and 8, Theorems 4 and 1

# Table 1 (7.6): EC-n (the first n triangles of EC-384): iTime (min.sec), objects per ray.
T1 = {100: ("14.15", 5.97), 200: ("34.24", 16.94), 300: ("31.27", 12.21), 384: ("31.13", 11.72)}
# Our own orientation study beside Table 1: the objects turned about the sphere's centre.
T1_TURNS = [("y", 15), ("y", 30), ("y", 45), ("x", 15), ("x", 30), ("x", 45)]
# Table 2 (7.7): stacked spheres; iTime SET, classical (the OCR's column order: SET first).
T2 = {15: ("14.41", "10.06"), 25: ("17.47", "17.39"), 35: ("21.11", "26.14")}
# Table 3 (7.7): triangles; the two times of each row in the OCR's order. Its header reads
# "Classical Ray Tracing, SET" (Table 2's reads "SET, Classical"); reading A follows the header.
T3 = {15: ("8.40", "10.13"), 24: ("13.22", "10.25"), 35: ("14.41", "8.30"), 50: ("20.33", "13.58")}
T3_SCENES = {15: ("ec-24", 15), 24: ("ec-24", None), 35: ("ec-96", 35), 50: ("ec-96", 50)}
# Table 4 (7.8): scene, objects, iTime without and with the oct tree marking of blank volumes.
T4 = [("ec-24", "24 triangles", "9.00", "8.30"), ("diagonal-5", "5 spheres", "17.26", "15.54"),
      ("diagonal-11", "11 spheres", "43.50", "25.34")]
# Table 5 (7.9): octree on EC-24, iTime (min.sec) by height 0-8, per bucket size n. Some entries
# have one digit after the point ("25.4"): 25:04 or 25:40; both readings are checked.
T5 = {2: ["25.4", "14.1", "13.5", "12.6", "13.17", "12.59", "11.43", "11.45", "11.54"],
      3: ["24.36", "14.1", "12.6", "11.47", "11.29", "12.14", "12.14", "12.31", "11.44"],
      5: ["24.32", "14.41", "12.26", "12.5", "11.45", "11.50", "11.56", "12.51", "12.20"]}
# Table 6 (7.10): by height, for 50,420 rays: iTot (millions), the columns printed as "Filter
# Ratio (%)" and "Hit Ratio (%)", objects per ray, iTime. Its times are Table 5's n = 5 column
# (12.4 and 11.55 where Table 5 prints 12.5 and 11.56), so n = 5.
T6 = [(.83, 2.54, 1.45, 16.46, "24.32"), (.34, 6.0, 3.5, 6.8, "14.41"), (.228, 9.79, 5.3, 4.52, "12.26"),
      (.176, 11.4, 6.08, 3.9, "12.4"), (.19, 11.8, 6.3, 3.8, "11.45"), (.18, 12.01, 6.37, 3.76, "11.50"),
      (.18, 12.04, 6.38, 3.75, "11.55"), (.18, 12.05, 6.39, 3.75, "12.51"), (.18, 12.05, 6.39, 3.75, "12.20")]
T6_RAYS = 50420
# Table 8 (7.13): image, SET cells, SET iTime, octree (H 8, n 1) iTime.
T8 = [("ec-96", 24, "14.44", "11.08"), ("ec-384", 16, "30.04", "15.43"), ("ec-450", 8, "49.17", "11.24"),
      ("image-x", 64, "4.01", "4.07"), ("image-x", 96, "3.54", "4.07")]
OCTREE_8_1 = ["--accel", "octree", "--octree-height", "8", "--octree-bucket", "1"]
SPD = ["balls", "gears", "lattice", "mount", "rings", "teapot", "tetra", "tree"]


def minsec_read(s, trailing):
    """Minutes.seconds; a single digit after the point read as 'dropped leading zero' (25.4 =
    25:04) or, with trailing, 'dropped trailing zero' (25.4 = 25:40)."""
    m, sec = s.split(".")
    return int(m) * 60 + (int(sec) * 10 if trailing and len(sec) == 1 else int(sec))


def ms(d):
    return f"{d['t'] * 1000:.2f}"


def big(name):
    return name.upper().replace("-", "_") if name == "image-x" else name.upper()


def rotation(axis, deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return {"x": [[1, 0, 0], [0, c, -s], [0, s, c]], "y": [[c, 0, s], [0, 1, 0], [-s, 0, c]]}[axis]


def nff_variant(src, dst, rot=None, first=None):
    """Copies one of our NFF files (scripts/experiments/gen-scenes' or write_sphere_scene's), turning its
    objects, not the camera or the lights, by the matrix rot about the origin (the EC sphere's
    centre) and keeping only its first `first` primitives."""
    def turn(v):
        return v if rot is None else [sum(rot[i][k] * v[k] for k in range(3)) for i in range(3)]

    def num(v):
        return " ".join(f"{x:.10g}" for x in v)

    lines = open(src).read().splitlines()
    out, n, i = [], 0, 0
    while i < len(lines):
        w = lines[i].split()
        if w and w[0] in ("p", "pp", "s"):
            n += 1
            keep = first is None or n <= first
            if w[0] == "s":
                if keep:
                    out.append(f"s {num(turn([float(x) for x in w[1:4]]))} {w[4]}")
                i += 1
                continue
            k = int(w[1])
            if keep:
                out.append(lines[i])
                for v in lines[i + 1:i + 1 + k]:
                    x = [float(t) for t in v.split()]
                    out.append(num(turn(x[:3])) + (" " + num(turn(x[3:6])) if w[0] == "pp" else ""))
            i += 1 + k
            continue
        out.append(lines[i])
        i += 1
    with open(dst, "w") as f:
        f.write("\n".join(out) + "\n")


def table1(r, quick):
    subs = (100, 384) if quick else tuple(T1)
    rows = {n: r.run(f"ec-{n}", *SET_OPTS) for n in subs}
    turns = T1_TURNS[1:2] if quick else T1_TURNS
    turned = {}
    for base in ((100,) if quick else (100, 384)):
        turned[(base, "-", 0)] = rows[base]
        for axis, deg in turns:
            name = f"ec-{base}-turned-{axis}{deg}"
            nff_variant(os.path.join(r.scenes, f"ec-{base}.nff"), os.path.join(r.scenes, name + ".nff"),
                        rot=rotation(axis, deg))
            turned[(base, axis, deg)] = r.run(name, *SET_OPTS)
    ref = rows[384]
    out = ["## Table 1: orientation of the objects against the image generation time (7.6)", "",
           f"`build/set_mpi ec-N.nff --mode shade {' '.join(SET_OPTS)}` (the prototype's slice walk, cubical "
           "marking, the default 8 by 8 cells: the text gives no cell count for this table; Table 7 shows our "
           "counts do not depend on it). The dissertation's Table 1 is not a rotation: it varies the "
           "\"orientation\" by deleting triangles from EC-384 (EC-100, EC-200, EC-300 are its first 100, 200, "
           "300 triangles). Each cell: **dissertation** / ours.", "",
           "| triangles | iTime (VAX min.sec / ours ms) | time / EC-384 | objects per ray | objects per ray / "
           "EC-384 | eye rays that hit (ours) | iAtt (ours) |", "|---|---|---|---|---|---|---|"]
    t384 = minsec(T1[384][0])
    for n, d in rows.items():
        tv, opr = T1[n]
        out.append(f"| {n} | **{tv}** / {ms(d)} | **{minsec(tv) / t384:.2f}** / {d['t'] / ref['t']:.2f} | "
                   f"**{opr:.2f}** / {d['opr']:.3f} | **{opr / T1[384][1]:.2f}** / {d['opr'] / ref['opr']:.2f} | "
                   f"{d['eye_hits']:,} | {d['att']:,} |")
    out += ["", "Orientation proper (our addition; the text's section title and its Kajiya citation are about "
            "turning the objects): the same files with every vertex turned about the sphere's centre, the "
            "camera and the light fixed (the script writes `ec-N-turned-AXISDEG.nff`; the cube under the EC "
            "mesh is already turned 45 degrees about y in `scripts/experiments/gen-scenes`).", "",
            "| scene | turned | objects per ray | iAtt | iAvd % | eye rays that hit | slices x+y+z | time ms | "
            "time / unturned |", "|---|---|---|---|---|---|---|---|---|"]
    for (base, axis, deg), d in turned.items():
        d0 = turned[(base, "-", 0)]
        out.append(f"| EC-{base} | {'-' if not deg else f'{deg} deg about {axis}'} | {d['opr']:.3f} | "
                   f"{d['att']:,} | {d['avd_pct']:.1f} | {d['eye_hits']:,} | {d['sx'] + d['sy'] + d['sz']} | "
                   f"{ms(d)} | {d['t'] / d0['t']:.2f} |")
    out.append("")
    return out, (rows, turned)


def reading1(res):
    rows, turned = res
    theirs = sorted(T1, key=lambda n: -T1[n][1])
    ours = sorted(rows, key=lambda n: -rows[n]["opr"])
    tv = [minsec(T1[n][0]) / T1[n][1] for n in T1]
    ref = rows[384]
    out = [f"**Reading.** Objects per ray, the dissertation: {' > '.join(f'EC-{n}' for n in theirs)}; ours: "
           f"{' > '.join(f'EC-{n}' for n in ours)} (" + ", ".join(f"EC-{n} {rows[n]['opr']:.3f}" for n in rows)
           + f"), {min(T1[n][1] / d['opr'] for n, d in rows.items()):.0f}-"
           f"{max(T1[n][1] / d['opr'] for n, d in rows.items()):.0f} times below the dissertation's level (Table 7's "
           "reason: our walk tests an object only where "
           "the ray crosses its extent's face rectangle, the prototype every object listed in the cells the ray "
           f"crosses). Agreed: EC-100 lowest (ours {rows[100]['opr'] / ref['opr']:.2f} of EC-384, theirs "
           f"{T1[100][1] / T1[384][1]:.2f})"]
    if 300 in rows:
        out.append(f" and EC-300 close to EC-384 (ours {rows[300]['opr'] / ref['opr']:.2f}, theirs "
                   f"{T1[300][1] / T1[384][1]:.2f}: the 84 missing triangles are hidden at the back)")
    out.append(".")
    if 200 in rows:
        e2 = rows[200]
        out.append(f" Not reproduced: the dissertation's peak at EC-200 ({T1[200][1] / T1[384][1]:.2f} times EC-384; "
                   f"ours {e2['opr'] / ref['opr']:.2f}). Ours follows the visible triangles (EC-200's eye rays hit "
                   f"{e2['eye_hits']:,} times, {e2['eye_hits'] / ref['eye_hits']:.2f} of EC-384's): a ray through "
                   f"the open left half of EC-200 crosses few extents' faces. Our reading of the peak, not checked "
                   f"against the prototype: with the left half missing, such a ray enters the hollow sphere and "
                   f"passes cells listing the extents of the right half's back triangles, and the prototype tested "
                   f"all of them (back faces do not stop it).")
    out.append(f" Times: the dissertation's follow its objects per ray ({min(tv):.0f}-{max(tv):.0f} VAX seconds per "
               f"object per ray across the four). Ours are {min(d['t'] for d in rows.values()) * 1000:.0f}-"
               f"{max(d['t'] for d in rows.values()) * 1000:.0f} ms and move by tens of percent between files with "
               f"nearly the same counts (EC-300 against EC-384), the noise of a shared 2-core machine at this size, "
               f"so we do not read them.")
    ts = {k: d for k, d in turned.items() if k[2]}
    for base in sorted({k[0] for k in ts}):
        d0 = turned[(base, "-", 0)]
        mine = {k: d for k, d in ts.items() if k[0] == base}
        lo = min(mine.items(), key=lambda kd: kd[1]["opr"])
        hi = max(mine.items(), key=lambda kd: kd[1]["opr"])
        hit = [d["eye_hits"] / d0["eye_hits"] for d in mine.values()]
        sl = [d["sx"] + d["sy"] + d["sz"] for d in mine.values()]
        out.append(f" Turned (our addition), EC-{base}: objects per ray {lo[1]['opr']:.3f} ({lo[0][2]} deg about "
                   f"{lo[0][1]}) to {hi[1]['opr']:.3f} ({hi[0][2]} deg about {hi[0][1]}) against {d0['opr']:.3f} "
                   f"unturned, eye-ray hits {min(hit):.2f}-{max(hit):.2f} of the unturned, {min(sl)}-{max(sl)} slices "
                   f"against {d0['sx'] + d0['sy'] + d0['sz']}"
                   + (": the silhouette stays a disc, so this is the method's own dependence on orientation, "
                      f"{100 * (hi[1]['opr'] / d0['opr'] - 1):+.0f}% at most for a sphere."
                      if min(hit) > 0.98 else ": turning the visible quarter away changes the image, and the "
                      "objects per ray follow the visible triangles."))
    return ["".join(out), ""]


def table23(r, quick):
    r2 = {}
    for n in ((15,) if quick else T2):
        r2[n] = (r.run(f"stacked-{n}", *SET_OPTS), r.run(f"stacked-{n}", "--accel", "classical"))
    r3 = {}
    for n in ((15,) if quick else T3):
        base, first = T3_SCENES[n]
        name = base if first is None else f"{base}-first{first}"
        if first is not None:
            nff_variant(os.path.join(r.scenes, base + ".nff"), os.path.join(r.scenes, name + ".nff"), first=first)
        r3[n] = (r.run(name, *SET_OPTS), r.run(name, "--accel", "classical"))
    out = ["## Tables 2 and 3: SET against classical ray tracing (7.7)", "",
           f"`build/set_mpi stacked-N.nff --mode shade {' '.join(SET_OPTS)}` against `--accel classical` "
           "(brute force: every ray against every object, the same intersection code). Each cell: "
           "**dissertation** (VAX min.sec) / ours (ms).", "",
           "Table 2, spheres (stacked-15/25/35: stacks of 5, docs/dissertation-scenes.md):", "",
           "| spheres | SET iTime | classical iTime | classical / SET | objects per ray SET / classical (ours) |",
           "|---|---|---|---|---|"]
    for n, (s, c) in r2.items():
        ts, tc = T2[n]
        out.append(f"| {n} | **{ts}** / {ms(s)} | **{tc}** / {ms(c)} | **{minsec(tc) / minsec(ts):.2f}** / "
                   f"{c['t'] / s['t']:.2f} | {s['opr']:.3f} / {c['opr']:.2f} |")
    out += ["", "Table 3, triangles: 15 = the first 15 triangles of EC-24 (`ec-24-first15.nff`, written by the "
            "script), 24 = EC-24, 35 and 50 = the first 35 and 50 of EC-96. The OCR's header lists "
            "\"Classical Ray Tracing\" before \"SET\" (Table 2's the other way round), so the two readings of each "
            "row's pair: A (classical first, as the header) and B (SET first, as Table 2).", "",
           "| triangles | times as printed | classical / SET, reading A | reading B | ours: SET ms | ours: classical "
           "ms | ours: classical / SET | objects per ray SET / classical (ours) |",
           "|---|---|---|---|---|---|---|---|"]
    for n, (s, c) in r3.items():
        x, y = T3[n]
        out.append(f"| {n} | **{x}**, **{y}** | **{minsec(x) / minsec(y):.2f}** | **{minsec(y) / minsec(x):.2f}** | "
                   f"{ms(s)} | {ms(c)} | {c['t'] / s['t']:.2f} | {s['opr']:.3f} / {c['opr']:.2f} |")
    out.append("")
    return out, (r2, r3)


def reading23(res):
    r2, r3 = res
    t2 = {n: c["t"] / st["t"] for n, (st, c) in r2.items()}
    t3 = {n: c["t"] / st["t"] for n, (st, c) in r3.items()}
    o2 = [c["opr"] / st["opr"] for st, c in r2.values()]
    o3 = [c["opr"] / st["opr"] for st, c in r3.values()]
    return [f"**Reading.** Counts: our SET tests {min(o2 + o3):.0f}-{max(o2 + o3):.0f} times fewer objects than brute "
            "force (objects per ray in the last column). Times, spheres (Table 2): classical / SET ours "
            + ", ".join(f"{x:.2f}" for x in t2.values()) + f" at {', '.join(map(str, t2))} spheres, the "
            "dissertation's 0.69, 0.99, 1.24: "
            + ("both rise with the spheres and cross 1 between 15 and 35, " if list(t2.values()) == sorted(t2.values())
               and len(t2) > 1 else "")
            + "near 1 at this size, where a ray-sphere test costs nanoseconds (60,000 rays times 35 spheres is a "
            "few milliseconds, as much as SET's walk plus the shading both pay) and single differences of 10-20% "
            "are within our run-to-run noise. Triangles "
            "(Table 3): ours classical / SET " + ", ".join(f"{x:.2f}" for x in t3.values())
            + f" at {', '.join(map(str, t3))}: "
            + ("SET wins at every size, 15 included (a triangle test costs more than a sphere test, so brute "
               "force loses earlier)" if all(x > 1 for x in t3.values()) else "SET does not win at every size")
            + "; the dissertation's SET loses at 15 (reading A: 0.85) and wins from 24 on (1.28-1.73). So the "
            "dissertation's direction (SET ahead as the objects grow) holds; where the crossover lies is a matter "
            "of constant costs, not of SET. Which column is which in Table 3: only reading A fits the text (SET slower at "
            "15, faster from 24 on, classical time growing with the triangles: 8.40, 13.22, 14.41, 20.33); "
            "under B classical would win at every size from 24 on, against 7.7's \"SET outperforms classical ray "
            "tracing for an image of 25 spheres or triangles\". Under A the dissertation's SET time falls from 24 "
            "to 35 triangles (10.25 to 8.30): EC-96's first 35 triangles are smaller and cover less of the image "
            "than all of EC-24.", ""]


def table4(r, quick):
    rows = {}
    for name, *_ in (T4[1:2] if quick else T4):
        rows[name] = (r.run(name, *SET_OPTS, "--no-blank-bypass"), r.run(name, *SET_OPTS))
    out = ["## Table 4: SET with and without the blank-volume bypass (oct tree marking, 7.8)", "",
           f"`build/set_mpi SCENE.nff --mode shade {' '.join(SET_OPTS)}` with and without `--no-blank-bypass` "
           "(5.5.3: the slice walk jumps over blank volumes marked by an octree). Each cell: **dissertation** "
           "(VAX min.sec) / ours (ms). Steps: slices stepped, all rays; blank jumps: the bypass's jumps.", "",
           "| objects | iTime without | iTime with | without / with | steps per ray without / with (ours) | "
           "blank jumps (ours, with) | iAtt without / with (ours) |", "|---|---|---|---|---|---|---|"]
    for name, what, t_no, t_yes in T4:
        if name not in rows:
            continue
        no, yes = rows[name]
        out.append(f"| {what} ({name}) | **{t_no}** / {ms(no)} | **{t_yes}** / {ms(yes)} | "
                   f"**{minsec(t_no) / minsec(t_yes):.2f}** / {no['t'] / yes['t']:.2f} | "
                   f"{no['steps'] / no['rays']:.2f} / {yes['steps'] / yes['rays']:.2f} | {yes['blank_jumps']:,} | "
                   f"{no['att']:,} / {yes['att']:,} |")
    out.append("")
    return out, rows


def reading4(rows):
    same = all(no["att"] == yes["att"] and no["avd"] == yes["avd"] for no, yes in rows.values())
    parts = [f"{name} {no['steps'] / yes['steps']:.2f} times fewer steps ({yes['blank_jumps']:,} jumps), time "
             f"without / with {no['t'] / yes['t']:.2f}" for name, (no, yes) in rows.items()]
    out = [f"**Reading.** The bypass changes only the walk, never the tests: iAtt and iAvd are "
           f"{'identical' if same else 'NOT identical'} with and without it, as they must be (it jumps over volumes "
           f"holding no object). With the bypass: " + "; ".join(parts) + ". "]
    if "ec-24" in rows:
        out.append("EC-24 has no blank volume to jump over (the sphere of triangles fills its box, 0 jumps), so "
                   "for us the bypass does nothing there and the time difference is noise; the dissertation's "
                   "1.06 there is small too. ")
    diag = [no["t"] / yes["t"] for name, (no, yes) in rows.items() if name.startswith("diagonal")]
    out.append("On the dispersed spheres the bypass saves about 40% of the steps, in the direction of the "
               "dissertation's finding (time 1.10 and 1.71 for 5 and 11 spheres); "
               + ("our times fall with the steps. " if diag and min(diag) > 1.1 else
                  "our times do not show it beyond the noise in this run: the runs take milliseconds, shading "
                  "included, and a step saved is nanoseconds, so the saving is a few percent of the time at "
                  "most; the steps are the measurement. ")
               + "The dissertation's growth of the gain from 5 to 11 spheres is not in our steps (the saving per "
               "ray is about the same for both), which with our scenes' guessed positions "
               "(docs/dissertation-scenes.md) says little. The dissertation's 17.26 to 43.50 minutes without the "
               "bypass say its per-slice step was expensive; ours is nanoseconds.")
    return ["".join(out), ""]


def table56(r, quick):
    heights = (0, 8) if quick else range(9)
    buckets = (5,) if quick else (2, 3, 5)
    rows = {(h, n): r.run("ec-24", "--accel", "octree", "--octree-height", str(h), "--octree-bucket", str(n))
            for n in buckets for h in heights}
    out = ["## Tables 5 and 6: octree height and bucket size on EC-24 (7.9, 7.10)", "",
           "`build/set_mpi ec-24.nff --mode shade --accel octree --octree-height H --octree-bucket n` (Glassner "
           "octree; a node holding more than n objects is split until height H; the smallest voxel, "
           "`--octree-min-voxel` 1e-4 of the root, never binds below height 13; the dissertation's .02 units "
           "of an 8-unit scene would bind at height 9, so not in this table either). Table 5, each cell: "
           "**dissertation** (VAX min.sec) / ours (ms) (ours: objects per ray).", "",
           "| H | " + " | ".join(f"n = {n}" for n in buckets) + " |", "|---" * (len(buckets) + 1) + "|"]
    for h in heights:
        out.append(f"| {h} | " + " | ".join(f"**{T5[n][h]}** / {ms(rows[(h, n)])} ({rows[(h, n)]['opr']:.2f})"
                                            for n in buckets) + " |")
    out += ["", "Rises of the time with the height (H - 1 to H), per bucket size: the dissertation's under both "
            "readings of its one-digit seconds (25.4 = 25:04 or 25:40), ours in trace time (and in objects per "
            "ray, which is deterministic):", ""]
    hs = list(heights)
    for n in buckets:
        lead = [h for i, h in enumerate(hs[1:], 1)
                if minsec_read(T5[n][h], False) > minsec_read(T5[n][hs[i - 1]], False)]
        trail = [h for i, h in enumerate(hs[1:], 1)
                 if minsec_read(T5[n][h], True) > minsec_read(T5[n][hs[i - 1]], True)]
        ot = [h for i, h in enumerate(hs[1:], 1) if rows[(h, n)]["t"] > rows[(hs[i - 1], n)]["t"]]
        oo = [h for i, h in enumerate(hs[1:], 1) if rows[(h, n)]["opr"] > rows[(hs[i - 1], n)]["opr"] + 1e-12]
        out.append(f"- n = {n}: dissertation rises at H = {', '.join(map(str, lead)) or 'none'} (leading-zero "
                   f"reading), {', '.join(map(str, trail)) or 'none'} (trailing-zero reading); ours: time rises at "
                   f"H = {', '.join(map(str, ot)) or 'none'}, objects per ray at H = {', '.join(map(str, oo)) or 'none'}.")
    out += ["", "Ours, what the octree walk costs: nodes of the tree and nodes stepped per ray (all rays):", "",
            "| H | " + " | ".join(f"n = {n}: nodes, steps per ray" for n in buckets) + " |",
            "|---" * (len(buckets) + 1) + "|"]
    for h in heights:
        out.append(f"| {h} | " + " | ".join(f"{rows[(h, n)]['nodes']:,}, {rows[(h, n)]['steps'] / rows[(h, n)]['rays']:.2f}"
                                            for n in buckets) + " |")
    out += ["", "Table 6 (n = 5: its iTime column is Table 5's n = 5 column). The printed labels do not fit "
            "their numbers: the column printed \"Hit Ratio (%)\" equals 24 / (objects per ray) to 0.1 (Table 7's "
            "filter ratio), and the one printed \"Filter Ratio (%)\" times iTot gives a nearly constant 20-22 "
            "thousand, a hit count, so it is hits / iTot. Both readings are shown: ours as labelled / ours as "
            "the numbers say. Objects per ray: iTot / rays fits theirs (16.46 x 50,420 = .83 million = iTot), so "
            "we print ours as iAtt / rays and iTot / rays.", "",
            "| H | iTot (millions) | \"Filter Ratio (%)\": as labelled (objects x rays / iAtt) / as the numbers "
            "say (hits / iTot %) | \"Hit Ratio (%)\": as labelled (hits / iTot %) / as the numbers say "
            "(24 / (iAtt / rays)) | objects per ray (ours iAtt / rays, iTot / rays) | iTime |",
            "|---|---|---|---|---|---|"]
    if 5 in buckets:
        for h in heights:
            d = rows[(h, 5)]
            itot, filt, hit, opr, tv = T6[h]
            out.append(f"| {h} | **{itot}** / {d['tot'] / 1e6:.3f} | **{filt}** / {d['filt']:.2f} / "
                       f"{d['hit_tot']:.2f} | **{hit}** / {d['hit_tot']:.2f} / {24 / d['opr']:.2f} | **{opr}** / "
                       f"{d['opr']:.2f}, {d['tot'] / d['rays']:.2f} | **{tv}** / {ms(d)} ms |")
    out.append("")
    return out, rows


def reading56(rows):
    hs = sorted({h for h, _ in rows})
    ns = sorted({n for _, n in rows})
    n5 = [rows[(h, 5)] for h in hs]
    d0, dl = n5[0], n5[-1]
    mono = all(rows[(b, n)]["opr"] <= rows[(a, n)]["opr"] + 1e-12 for n in ns for a, b in zip(hs, hs[1:]))
    out = [f"**Reading.** Objects per ray fall with the height as in Table 6 (n = 5: ours {d0['opr']:.2f} at H = "
           f"{hs[0]} to {dl['opr']:.2f} at H = {hs[-1]}, theirs 16.46 to 3.75) and "
           f"{'never rise, for any bucket size' if mono else 'RISE somewhere (see the list)'}. At H = 0 (one "
           f"leaf) both test nearly every triangle on every ray that enters the box (ours {d0['opr']:.2f}, theirs "
           "16.46: the scenes are comparable there). Deeper, ours tests fewer: our octree has a mailbox (iAvd "
           f"{dl['avd']:,} of iTot {dl['tot']:,} at H = {hs[-1]}, n = 5; ours iTot / rays {dl['tot'] / dl['rays']:.2f} "
           "against their 3.75), and the dissertation's iTot = O/R x rays says its O/R counted the repeats. "]
    if 2 in ns and len(hs) > 3:
        h_min = min(hs, key=lambda h: rows[(h, 2)]["t"])
        a2, b2 = rows[(h_min, 2)], rows[(hs[-1], 2)]
        nodes = rows[(2, 2)]
        seen = b2["t"] > 1.2 * a2["t"] and hs[-1] != h_min
        out.append(f"The anomaly of Lemma 31, time not monotone in the height, is in the dissertation's times "
                   f"(rises listed above) while its objects per ray fall at every step. Ours, at n = 2: the "
                   f"fastest height is H = {h_min} ({ms(a2)} ms); at H = {hs[-1]} the objects per ray are the "
                   f"lowest ({b2['opr']:.2f} against {a2['opr']:.2f}) but the time is {ms(b2)} ms"
                   + (", the anomaly in kind" if seen else ", no clear rise beyond the noise")
                   + f". What drives it is deterministic: from H = 2 to H = {hs[-1]} the tree grows from "
                   f"{nodes['nodes']:,} to {b2['nodes']:,} nodes and a ray steps through "
                   f"{nodes['steps'] / nodes['rays']:.2f} then {b2['steps'] / b2['rays']:.2f} nodes (the table "
                   f"above): more, smaller voxels to hop through, Lemma 31's own explanation, against fewer tests. "
                   f"At n = 3 and 5 the nodes stepped grow less and our times fall to H = 2-3 and then wander "
                   f"within the noise. Single rises of 10-40% in our times are noise: the runs take milliseconds "
                   f"on a 2-core machine others were benchmarking on (compare a row of Table 5 with the same "
                   f"counts at n = 2, 3, 5 for H = 0-2). As in Lemma 32, no bucket size is best at every height.")
    return ["".join(out), ""]


def table8(r, quick):
    todo = T8[::3] if quick else T8
    oct_rows, set_rows, dflt = {}, {}, {}
    for name, cells, *_ in todo:
        set_rows[(name, cells)] = r.run(name, *SET_OPTS, "--cells", f"{cells}x{cells}")
        if name not in oct_rows:
            oct_rows[name] = r.run(name, *OCTREE_8_1)
            dflt[name] = r.run(name)
    out = ["## Table 8: SET against the octree (7.13)", "",
           f"`build/set_mpi SCENE.nff --mode shade {' '.join(SET_OPTS)} --cells NxN` against "
           f"`{' '.join(OCTREE_8_1)}` (the dissertation's H, n = 8, 1), and our default SET (`build/set_mpi "
           "SCENE.nff`: brick walk, varying cell size) for reference. Each cell: **dissertation** (VAX min.sec) "
           "/ ours (ms). The OCR's columns: image, SET cells, SET iTime, octree H.n, octree iTime (the octree's "
           "IMAGE_X time is the same 4.07 in both rows, as it should be: cells are SET's).", "",
           "| image | SET cells | SET iTime | octree iTime | SET / octree | objects per ray SET / octree (ours) | "
           "steps per ray SET / octree (ours) | ours default SET: ms, objects per ray |",
           "|---|---|---|---|---|---|---|---|"]
    for name, cells, ts, to in todo:
        s, o, d = set_rows[(name, cells)], oct_rows[name], dflt[name]
        out.append(f"| {big(name)} | {cells} by {cells} | **{ts}** / {ms(s)} | **{to}** / {ms(o)} | "
                   f"**{minsec(ts) / minsec(to):.2f}** / {s['t'] / o['t']:.2f} | {s['opr']:.3f} / {o['opr']:.3f} | "
                   f"{s['steps'] / s['rays']:.2f} / {o['steps'] / o['rays']:.2f} | {ms(d)}, {d['opr']:.3f} |")
    out.append("")
    return out, (set_rows, oct_rows, dflt)


def reading8(res):
    set_rows, oct_rows, dflt = res
    ratio = {k: st["t"] / oct_rows[k[0]]["t"] for k, st in set_rows.items()}
    theirs = {(n, c): minsec(ts) / minsec(to) for n, c, ts, to in T8}
    agree = [k for k in ratio if (ratio[k] < 1) == (theirs[k] < 1)]
    out = ["**Reading.** SET / octree time, ours against theirs: "
           + "; ".join(f"{big(n)} {c} by {c} {ratio[(n, c)]:.2f} / {theirs[(n, c)]:.2f}" for n, c in ratio)
           + f". The winner agrees on {len(agree)} of {len(ratio)} rows. "]
    ec = [k for k in set_rows if k[0] != "image-x"]
    if ec:
        beat = all(ratio[k] < 1 for k in ec)
        out.append("On the EC images our slice walk " + ("beats" if beat else "does not always beat")
                   + " the octree (H 8, n 1) where the dissertation's SET lost by 1.3-4.3 times: our SET tests "
                   "fewer objects per ray ("
                   + ", ".join(f"{set_rows[k]['opr']:.2f} / {oct_rows[k[0]]['opr']:.2f}" for k in ec)
                   + " SET / octree) and the octree with a bucket of 1 is split to the full height wherever two "
                   "triangles meet, so a ray steps through many voxels (steps per ray in the table). The "
                   "dissertation's SET time grew with the image (14.44, 30.04, 49.17 minutes) although its cells "
                   "got coarser: the prototype's cost per slice stepped, which ours does not have. ")
    if ("ec-450", 8) in set_rows:
        o4, o3 = oct_rows["ec-450"], oct_rows["ec-384"]
        out.append(f"The \"sudden decline\" of the octree from EC-384 to EC-450 (15.43 to 11.24 minutes) is not in "
                   f"ours ({ms(o3)} to {ms(o4)} ms, objects per ray {o3['opr']:.3f} to {o4['opr']:.3f}): our EC-450 "
                   f"is EC-384 with 22 triangles split, nearly the same image (inferred, docs/dissertation-scenes.md); "
                   f"Table 9's 335 planes say the dissertation's EC-450 was a different, less regular mesh. ")
    if ("image-x", 64) in set_rows:
        s6, o = set_rows[("image-x", 64)], oct_rows["image-x"]
        out.append(f"IMAGE_X, built by the dissertation to favour SET (three triangles far apart: long vertical "
                   f"octree traversals): the dissertation's SET wins slightly, ours "
                   f"{'loses' if s6['t'] > o['t'] else 'wins'} ({ms(s6)} against "
                   f"{ms(o)} ms) although it tests {o['opr'] / s6['opr']:.0f} times fewer objects: with three "
                   f"triangles the test count is no cost, and what is left is the walk (the slice walk steps "
                   f"{s6['steps'] / s6['rays']:.2f} slices a ray, the octree {o['steps'] / o['rays']:.2f} nodes) and "
                   f"the {64 * 64:,}-{96 * 96:,} cells per slice the slice walk reads. ")
    out.append("Our default SET (brick walk, varying cells), ms against the octree's: "
               + "; ".join(f"{big(n)} {ms(d)} / {ms(oct_rows[n])}" for n, d in dflt.items())
               + ". Times are milliseconds and noisy; the counts are exact.")
    return ["".join(out), ""]


def theorem4(r, quick):
    scenes = ["tetra", "lattice"] if quick else SPD
    counts = (8, 16) if quick else (8, 16, 32, 64)
    res = "32x32" if quick else "128x128"
    rows = {}
    for sc in scenes:
        path = os.path.join(sr.SHARED, "scenes", "spd", sc + ".nff")
        rows[sc] = {c: r.run(sc, *SET_OPTS, "--cells", f"{c}x{c}", "--res", res, mode="primary", path=path,
                             hits=True, repeat=1) for c in counts}
    out = ["## Theorem 4: four times the cells never raise the objects per ray (7.12)", "",
           "Theorem 4 (with Lemma 36): with N2 = 4 x N1 cells per slice, the slices unchanged, each old cell "
           "split into four, the objects a ray meets before its proper intersection, and so the image "
           "generation time, cannot increase. Checked on every SPD scene at its default size, "
           f"`build/set_mpi ../shared/scenes/spd/SCENE.nff --mode primary {' '.join(SET_OPTS)} --cells NxN "
           f"--res {res}` for N = {', '.join(map(str, counts))} (each step doubles N along both axes: 4 times "
           "the cells; nearest-hit eye rays only, one run each). Objects per ray = iAtt / eye rays; the hit "
           "maps (`--hits`) must also be identical.", "",
           "| scene | objects | " + " | ".join(f"O/R at {c} by {c}" for c in counts) + " | never increases | "
           "hit maps identical | trace ms at " + ", ".join(map(str, counts)) + " |",
           "|---|---|" + "---|" * len(counts) + "---|---|---|"]
    for sc, d in rows.items():
        o = [d[c]["opr"] for c in counts]
        ok = all(b <= a for a, b in zip(o, o[1:]))
        same = len({d[c]["hits_sha"] for c in counts}) == 1
        out.append(f"| {sc} | {d[counts[0]]['n']:,} | " + " | ".join(f"{x:.4f}" for x in o)
                   + f" | {'yes' if ok else '**NO**'} | {'yes' if same else '**NO**'} | "
                   + ", ".join(f"{d[c]['t'] * 1000:.0f}" for c in counts) + " |")
    out.append("")
    return out, rows


def reading_th4(rows):
    ok = [sc for sc, d in rows.items() if all(d[b]["opr"] <= d[a]["opr"] for a, b in zip(sorted(d), sorted(d)[1:]))]
    equal = [sc for sc, d in rows.items() if len({x["att"] for x in d.values()}) == 1]
    tr = {sc: d[max(d)]["t"] / d[min(d)]["t"] for sc, d in rows.items()}
    lo, hi = min(tr.values()), max(tr.values())
    return [f"**Reading.** Objects per ray never increase on {len(ok)} of {len(rows)} scenes"
            + (f", and are exactly equal at every cell count on {len(equal)} of them" if equal else "")
            + ": for us the theorem holds trivially, because the walk tests an object only where the ray "
            "crosses its extent's face rectangle, so the cells speed up the lookup but never change which "
            "objects are tested (Table 7's reading). The theorem's claim on time is another matter: going from "
            f"the coarsest to the finest cells our trace time changes by a factor {lo:.2f}-{hi:.2f} across the "
            "scenes, up on some and down on others (one run each, so partly noise): with the tests fixed, what "
            "remains is the lookup and the memory it touches (64 by 64 cells per slice is hundreds of MB on balls "
            "and tree), costs the proof's count of objects leaves out, so the theorem's time claim is not borne "
            "out beyond its count. Scope: the theorem "
            "speaks of the objects met before the proper, i.e. nearest, intersection. It does not apply to "
            "any-hit queries (shadow rays), which stop at the first blocker found: a finer cell can change the "
            "order in which blockers are found, so nothing bounds the count; nor to the fixed and varying "
            "cell-size methods (`--cell-size fixed|varying`, 5.6.1), whose cells are not a 2 x 2 split of "
            "coarser ones (Lemma 34's counter-example: a 3 by 3 cell can hold more objects than any 2 by 2 "
            "cell), and which `--cells` does not set.", ""]


def write_sphere_scene(path):
    """One sphere of radius 1 at the origin, the eye 20 away on the z axis: Theorem 1's camera rays."""
    with open(path, "w") as f:
        f.write("# one unit sphere at the origin (scripts/experiments/experiments tables, Theorem 1)\n"
                "v\nfrom 0 0 20\nat 0 0 0\nup 0 1 0\nangle 7\nhither 0.01\nresolution 400 400\n"
                "b 0.5 0.5 0.5\nl 0 0 1000 1 1 1\nf 0.8 0.8 0.8 0.9 0 1 0 1\ns 0 0 0 1\n")


def theorem1_geometry():
    """Exact values for r = 1: the sphere, the cube, and Theorem 1's SET extent, the cube with its
    eight corners cut off by the planes tangent to the sphere across the diagonals,
    {|x|, |y|, |z| <= 1, |x| + |y| + |z| <= sqrt 3} (6.3: the pyramids P(A'B'C'D), height
    (sqrt 3 - 1) r, reach past the sub-cube by three pyramids P(A'12A) each)."""
    s3 = math.sqrt(3)
    corner = (3 - s3) ** 3 / 6           # P(A'B'C'D): a right-corner tetrahedron, legs 3 - sqrt 3
    small = (2 - s3) ** 3 / 6            # P(A'12A): legs 2 - sqrt 3
    vol = corner - 3 * small             # VOL: the corner pyramid inside its sub-cube
    ext = 8 - 8 * vol
    sph = 4 * math.pi / 3
    # face areas: 6 diamonds |x| + |y| <= sqrt 3 - 1 on the cube's faces, 8 on the corner planes;
    # every face is tangent to the sphere, so the surface is 3 x volume
    diamond = 2 * (s3 - 1) ** 2
    tri = (3 * ext - 6 * diamond) / 8
    return dict(corner=corner, small=small, vol=vol, ext=ext, sph=sph, cube=8.0, diamond=diamond, tri=tri)


PLANES = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
CORNERS = [(a, b, c) for a in (1, -1) for b in (1, -1) for c in (1, -1)]


def line_meets(np, o, d, normals, offsets):
    """Whether each line o + t d (any t) meets the polytope {x: n . x <= h}."""
    no, nd = o @ normals.T, d @ normals.T
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (offsets - no) / nd
    lo = np.where(nd < 0, t, -np.inf).max(axis=1)
    hi = np.where(nd > 0, t, np.inf).min(axis=1)
    parallel_out = ((np.abs(nd) < 1e-300) & (no > offsets)).any(axis=1)
    return (lo <= hi) & ~parallel_out


def projected_area(g, u):
    """Area of the shadow of a convex polytope along unit u: half the sum of |n . u| x face area."""
    s3 = math.sqrt(3)
    cube = sum(abs(sum(a * b for a, b in zip(n, u))) for n in PLANES) * g["diamond"]
    corner = sum(abs(sum(a * b for a, b in zip(n, u))) / s3 for n in CORNERS) * g["tri"]
    return (cube + corner) / 2


def theorem1(r, quick):
    import numpy as np
    g = theorem1_geometry()
    s3 = math.sqrt(3)
    rng = np.random.default_rng(1)
    n_pts = 20000 if quick else 4_000_000
    n_lines = 20000 if quick else 2_000_000
    chunk = 250_000
    cube_n = np.array(PLANES, dtype=float)
    ext_n = np.vstack([cube_n, np.array(CORNERS, dtype=float) / s3])
    cube_h, ext_h = np.ones(6), np.ones(14)
    # volumes: points uniform in the cube
    in_s = in_e = 0
    for k in range(0, n_pts, chunk):
        p = rng.uniform(-1, 1, (min(chunk, n_pts - k), 3))
        in_s += int(((p * p).sum(1) <= 1).sum())
        in_e += int((np.abs(p).sum(1) <= s3).sum())
    v_s, v_e = 8 * in_s / n_pts, 8 * in_e / n_pts

    def lines(direction):
        """Counts of lines meeting the sphere, the cube, the SET extent: isotropic (direction None:
        the motion-invariant measure, uniform direction, uniform offset in a disc of radius sqrt 3
        across it) or all parallel to one direction."""
        hit = {"s": 0, "c": 0, "e": 0}
        for k in range(0, n_lines, chunk):
            m = min(chunk, n_lines - k)
            if direction is None:
                d = rng.normal(size=(m, 3))
                d /= np.linalg.norm(d, axis=1)[:, None]
            else:
                d = np.tile(np.array(direction, dtype=float) / np.linalg.norm(direction), (m, 1))
            a = np.cross(d, np.where(np.abs(d[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]]))
            a /= np.linalg.norm(a, axis=1)[:, None]
            b = np.cross(d, a)
            rho, phi = s3 * np.sqrt(rng.uniform(size=m)), rng.uniform(0, 2 * math.pi, m)
            o = (rho * np.cos(phi))[:, None] * a + (rho * np.sin(phi))[:, None] * b
            hit["s"] += int((rho < 1).sum())
            hit["c"] += int(line_meets(np, o, d, cube_n, cube_h).sum())
            hit["e"] += int(line_meets(np, o, d, ext_n, ext_h).sum())
        return hit

    mc = {"isotropic": lines(None), "axis": lines((0, 0, 1)), "diagonal": lines((1, 1, 1))}
    theory = {"isotropic": (1 - g["sph"] / g["cube"], 1 - g["sph"] / g["ext"]),
              "axis": (1 - math.pi / projected_area(dict(g, diamond=4.0, tri=0.0), (0, 0, 1)),
                       1 - math.pi / projected_area(g, (0, 0, 1))),
              "diagonal": (1 - math.pi / projected_area(dict(g, diamond=4.0, tri=0.0), (1 / s3,) * 3),
                           1 - math.pi / projected_area(g, (1 / s3,) * 3))}
    # the camera of sphere-1.nff: the same rays as set_mpi's pixel centres (interface.md)
    sph_path = os.path.join(r.scenes, "sphere-1.nff")
    write_sphere_scene(sph_path)
    res = (100, 100) if quick else (400, 400)
    w, h = res
    tan = math.tan(math.radians(7) / 2)
    i, j = np.meshgrid(np.arange(w), np.arange(h))
    d = np.stack([((2 * (i + 0.5) - w) / h) * tan, -((2 * (j + 0.5) - h) / h) * tan, -np.ones_like(i, float)],
                 axis=-1).reshape(-1, 3)
    d /= np.linalg.norm(d, axis=1)[:, None]
    o = np.tile([0.0, 0.0, 20.0], (len(d), 1))
    dist = np.linalg.norm(np.cross(o, d), axis=1)
    cam = {"s": int((dist < 1).sum()), "c": int(line_meets(np, o, d, cube_n, cube_h).sum()),
           "e": int(line_meets(np, o, d, ext_n, ext_h).sum())}
    runs = {m: r.run("sphere-1", *SET_OPTS, "--marking", m, "--res", f"{w}x{h}", mode="primary")
            for m in ("cubical", "sphere")}
    return None, dict(g=g, v_s=v_s, v_e=v_e, n_pts=n_pts, n_lines=n_lines, mc=mc, theory=theory, cam=cam,
                      runs=runs, res=res)


def theorem1_out(x):
    g, mc, th, cam, runs = x["g"], x["mc"], x["theory"], x["cam"], x["runs"]
    se_v = 8 * math.sqrt(x["v_e"] / 8 * (1 - x["v_e"] / 8) / x["n_pts"]) / g["sph"]
    diss_vol = .33974 - .00320
    out = ["## Theorem 1 and the 47% / 22% miss rates for spheres (6.3, 5.6.2)", "",
           "Theorem 1: \"The volume covered by SET is 1.27 times the volume of the sphere or less\"; the proof "
           "takes the cube around the sphere (side 2r) and cuts off its eight corners by the planes tangent to "
           "the sphere across the body diagonals: each corner pyramid P(A'B'C'D) has height (sqrt 3 - 1) r and "
           "reaches past its sub-cube, so three small pyramids P(A'12A) come off it. The extent is "
           "{|x|, |y|, |z| <= r, |x| + |y| + |z| <= sqrt 3 r}. 5.6.2 and the notes to Lemma 1 then say that for "
           "\"a large number of random rays\" the misses over the tests equal the excess volume over the "
           "extent's volume: 0.9 / 1.9 = 47% for the cube, 0.27 / 1.27 = 22% (\"around\") for SET. All values "
           "for r = 1; computed by `theorem1_geometry`, checked by Monte Carlo (numpy, seed 1).", "",
           "| | exact | dissertation | Monte Carlo |", "|---|---|---|---|",
           f"| corner pyramid P(A'B'C'D) = (3 - sqrt 3)^3 / 6 | {g['corner']:.5f} | **.33974** | |",
           f"| small pyramid P(A'12A) = (2 - sqrt 3)^3 / 6 | {g['small']:.5f} | **.00320** | |",
           f"| VOL = corner - 3 x small | {g['vol']:.5f} | **.33653** (= .33974 - .00320: one small pyramid "
           f"taken off, not three; .33974 - 3 x .00320 = {.33974 - 3 * .00320:.5f}) | |",
           f"| SET extent = 8 - 8 VOL | {g['ext']:.5f} | **5.30773** | {x['v_e']:.5f} ({x['n_pts']:,} points "
           f"in the cube) |",
           f"| SET extent / sphere | {g['ext'] / g['sph']:.4f} | **1.267** (8 - 8 x {diss_vol:.5f} over 4.18879) | "
           f"{x['v_e'] / g['sph']:.4f} +- {se_v:.4f} |",
           f"| cube / sphere (Lemma 1: excess .9098) | {8 / g['sph']:.4f} | **1.9** | |", "",
           f"**The arithmetic of Theorem 1 is off**: .33974 - 3 x .00320 = {.33974 - 3 * .00320:.5f}, not "
           f".33653 (the text subtracts one small pyramid instead of three), which gives 8 - 8 x "
           f"{.33974 - 3 * .00320:.5f} = {8 - 8 * (.33974 - 3 * .00320):.5f} r^3 = "
           f"{(8 - 8 * (.33974 - 3 * .00320)) / g['sph']:.3f} times the sphere's volume, not 1.267; the exact "
           f"value is {g['ext'] / g['sph']:.4f}, which the Monte Carlo volume confirms. So \"1.27 times or less\" "
           f"and Theorem 2's \"at most 27 percent\" should read 1.28 and 28 percent.", "",
           "Miss rates: the fraction of lines meeting the extent that miss the sphere. \"Random rays\" is "
           "ambiguous, so three readings, each by Monte Carlo "
           f"({x['n_lines']:,} lines per reading, offsets uniform in a disc of radius sqrt 3 across the "
           "direction) and exactly: isotropic random lines (the motion-invariant measure: a uniform direction "
           "and offset), for which the Cauchy-Crofton formula gives 1 - (sphere's surface / extent's surface); "
           "parallel rays from a far eye on an axis (7.5's eye on the z axis, the cube axis-aligned as SET's "
           "slices make it); parallel rays along a body diagonal. Then the rays of a real camera: "
           f"`sphere-1.nff` (written by the script: a unit sphere 20 away, 7 degree view, {x['res'][0]} x "
           f"{x['res'][1]}), counted in numpy through the same pixel centres and by set_mpi "
           f"(`--mode primary {' '.join(SET_OPTS)} --marking cubical|sphere`: misses = 1 - hits / iAtt).", "",
           "| rays | cube: Monte Carlo / exact | SET extent: Monte Carlo / exact | dissertation (cube / SET) |",
           "|---|---|---|---|"]
    names = {"isotropic": "isotropic random lines", "axis": "parallel, along an axis",
             "diagonal": "parallel, along a body diagonal"}
    for k, lab in names.items():
        m = mc[k]
        se = lambda p, n: 100 * math.sqrt(p * (1 - p) / n)  # noqa: E731
        pc, pe = 1 - m["s"] / m["c"], 1 - m["s"] / m["e"]
        out.append(f"| {lab} | {100 * pc:.2f}% +- {se(pc, m['c']):.2f} / {100 * th[k][0]:.2f}% | {100 * pe:.2f}% "
                   f"+- {se(pe, m['e']):.2f} / {100 * th[k][1]:.2f}% | " + ("**47%** / **22%**" if k == "isotropic"
                                                                             else "") + " |")
    rc, rs = runs["cubical"], runs["sphere"]
    out.append(f"| camera rays of sphere-1.nff (numpy count) | {100 * (1 - cam['s'] / cam['c']):.2f}% "
               f"({cam['c']:,} rays meet the cube, {cam['s']:,} the sphere) | {100 * (1 - cam['s'] / cam['e']):.2f}% "
               f"({cam['e']:,} meet the extent) | |")
    out.append(f"| the same rays in set_mpi | `--marking cubical`: {100 * (1 - rc['hits'] / rc['att']):.2f}% "
               f"({rc['att']:,} tests, {rc['hits']:,} hits) | `--marking sphere` (6.2's central-slice marks, "
               f"corrected): {100 * (1 - rs['hits'] / rs['att']):.2f}% ({rs['att']:,} tests) | |")
    out.append("")
    return out


def reading_th1(x):
    g, th, cam, rc = x["g"], x["theory"], x["cam"], x["runs"]["cubical"]
    agree = "equal to" if rc["att"] == cam["c"] and rc["hits"] == cam["s"] else "not equal to"
    return [f"**Reading.** Under isotropic random lines the dissertation's volume argument is right, and not by "
            f"luck: every face of the cube and of the SET extent is tangent to the sphere, so the surface is 3 / r "
            f"times the volume and Crofton's surface ratio equals the volume ratio. The cube's 47% is then "
            f"exact ({100 * th['isotropic'][0]:.2f}% = 1 - pi / 6); the SET extent's exact rate is "
            f"{100 * th['isotropic'][1]:.2f}% (1 - 1 / {g['ext'] / g['sph']:.4f}), not 0.27 / 1.27 = 21.3%: "
            f"\"around 22\" holds, but with the corrected 1.279, not the printed 1.267 (0.267 / 1.267 = 21.1%). "
            f"Under the other reading, all rays from one far direction, the rates depend on the direction: along "
            f"an axis the cube misses only {100 * th['axis'][0]:.1f}% (1 - pi / 4) and the extent "
            f"{100 * th['axis'][1]:.1f}%; along a diagonal {100 * th['diagonal'][0]:.1f}% and "
            f"{100 * th['diagonal'][1]:.1f}%. A real camera 20 radii away sees the cube's sides too: "
            f"{100 * (1 - cam['s'] / cam['c']):.1f}% for the cube. set_mpi's cubical marking tests exactly the rays "
            f"that meet the cube (its counts are {agree} numpy's); its sphere marking (central slices, with the "
            f"corrections of docs/set.md) is finer than Theorem 1's ideal extent and almost never misses. The "
            f"dissertation's Note after Theorem 2 (a discrete extent is larger than the ideal one) applies to the "
            f"prototype's cells, not to our exact face tests.", ""]


PARTS = [("t1", "Table 1", table1, reading1), ("t23", "Tables 2 and 3", table23, reading23),
         ("t4", "Table 4", table4, reading4), ("t56", "Tables 5 and 6", table56, reading56),
         ("t7", "Table 7", table7, reading7), ("t8", "Table 8", table8, reading8),
         ("t9", "Table 9", table9, reading9), ("t10", "Table 10", table10, reading10),
         ("th4", "Theorem 4", theorem4, reading_th4), ("th1", "Theorem 1", theorem1, reading_th1)]


def tables(a):
    started = time.time()
    only = set(a.only.split(",")) if a.only else {k for k, *_ in PARTS}
    unknown = only - {k for k, *_ in PARTS}
    if unknown:
        raise SystemExit(f"experiments tables: unknown --only part(s) {', '.join(sorted(unknown))}")
    if "th4" in only and not os.path.isdir(os.path.join(sr.SHARED, "scenes", "spd")):
        raise SystemExit(f"experiments tables: {sr.SHARED}/scenes/spd not found (Theorem 4 runs the SPD scenes)")
    if a.quick:
        a.repeat = 1
    body = []
    with tempfile.TemporaryDirectory() as tmp:
        scenes = os.path.join(tmp, "scenes")
        subprocess.run([sys.executable, os.path.join(sr.ROOT, "scripts", "experiments", "gen-scenes"), "--out", scenes],
                       check=True, capture_output=True)
        r = Runner(tmp, scenes, a.repeat)
        for key, title, run, reading in PARTS:
            if key not in only:
                continue
            print(title, flush=True)
            out, rows = run(r, a.quick)
            body += (theorem1_out(rows) if key == "th1" else out) + reading(rows)
    lines = [results_header.header("The dissertation's Tables 1-10 and Theorems 1 and 4, rerun",
                                   binary=sr.BINARY).rstrip("\n"), "",
             f"Runs: {r.n} of set_mpi in {time.time() - started:.0f} s (each configuration "
             f"{a.repeat} times, Theorem 4's once: the counts are deterministic, the time is the smallest "
             "`time.trace_s`)." + (" **--quick: a smoke check of the script, not results.**" if a.quick else ""),
             "",
             "Scenes from `scripts/experiments/gen-scenes` (docs/dissertation-scenes.md), at their 256 x 160, `--mode shade` "
             "(eye and shadow rays: the dissertation's ray counts, e.g. 50,509 for EC-24, are 40,960 pixels plus "
             "shadow rays, 7.2 counts all rays generated); Theorem 4 on the SPD scenes. Our counts from the "
             "`--stats` JSON: iAtt = `intersections.attempted`, iAvd = `intersections.avoided`, iTot = their sum, "
             "hits = the tests that hit (`per_kind.*.test_hits`), objects per ray = iAtt / `rays.total`, filter "
             "ratio = objects x rays / iAtt. The dissertation's VAX-11/780 minutes are not comparable with our "
             "milliseconds (which include shading and are within the noise of a shared 2-core machine at a few "
             "percent): compare the time-free counts, and the times relative within one table.", "",
             "The dissertation's numbers are from its OCR text (`/work/shared/docs/set-dissertation.txt`); "
             "a `?` marks a column whose meaning is ambiguous in the text. \"SET\" below is the prototype's "
             f"set-up, `{' '.join(SET_OPTS)}` (the slice walk of 5.4.3, N x N cells per slice, cubical marking), "
             "unless a table says otherwise.", ""]
    lines += body
    lines += ["## The runs", "", "```"] + list(dict.fromkeys(r.cmds)) + ["```", ""]
    os.makedirs(a.out_dir, exist_ok=True)
    path = os.path.join(a.out_dir, "tables.md")
    with open(path, "w") as f:
        f.write("\n".join(lines))
    print(f"wrote {path} ({r.n} runs, {time.time() - started:.0f} s)")
    return 0


def add_parser(sub, default_out):
    p = sub.add_parser("tables", help="the dissertation's Tables 1-10 and Theorems 1 and 4 beside ours")
    p.add_argument("--out-dir", default=default_out)
    p.add_argument("--repeat", type=int, default=3, help="runs per configuration; the smallest time [3]")
    p.add_argument("--quick", action="store_true", help="a few configurations of every part, once each")
    p.add_argument("--only", help="comma-separated parts: " + ",".join(k for k, *_ in PARTS) + " [all]")
    return p
