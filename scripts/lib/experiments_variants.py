"""`scripts/experiments/experiments variants`: the variants of the dissertation's chapter 8 that it
proposes and never ran, each against the slice walk's default (`--walk slices`: the cell array
over varying cells, the mailbox), on the SPD scenes at their default sizes and the dissertation's
own test scenes (scripts/experiments/gen-scenes): 8.5's slice-object-lists (`--cell-store list`)
and quadtree per slice (`--cell-store quadtree`), 8.6's intersection tree (`--intersect-tree`,
when built) and 8.8's unmarking (`--repeat-check unmark`). The brick walk, the default walk,
stands beside for scale.

Each configuration runs eye rays alone (`--mode primary`, its hit map compared with the
reference's) and the whole shading (`--mode shade`, `--spd` on the SPD scenes, its image compared),
one thread, the least trace time of --repeat rounds (configurations in alternating order).
Memory is the `bytes` statistic (everything the structure keeps; with unmarking its occurrence
index and one thread's scratch copy of the lists), objects per ray the tests made per ray, per
ray kind from the statistics' per_kind.

usage: scripts/experiments/experiments variants [--quick] [--repeat 2] [--res 256x256]
                                    [--scenes balls,...,ec-24,...] [--out-dir docs/results/experiments]
"""
import csv
import filecmp
import math
import os
import shlex
import subprocess
import sys
import tempfile
import time

import results_header
import setmpi_run as sr

SPD = ["balls", "gears", "lattice", "mount", "rings", "teapot", "tetra", "tree"]
# gen-scenes' files (docs/dissertation-scenes.md) the part runs: the EC series and the others.
DISSERTATION = ["image-x", "ec-24", "ec-96", "ec-384", "ec-450", "stacked-25", "diagonal-11"]
DISSERTATION_RES = "1024x640"
SLICES = ["--walk", "slices"]
# (key, label, section, options)
CONFIGS = [
    ("array", "slice walk: cell array, mailbox (reference)", None, SLICES),
    ("list", "8.5 one list per slice (--cell-store list)", "8.5", SLICES + ["--cell-store", "list"]),
    ("quadtree", "8.5 quadtree per slice (--cell-store quadtree)", "8.5", SLICES + ["--cell-store", "quadtree"]),
    ("unmark", "8.8 unmarking (--repeat-check unmark)", "8.8", SLICES + ["--repeat-check", "unmark"]),
    ("plane", "8.7.1 plane marks (--marking plane), for Lemma 38", "8.7.1", SLICES + ["--marking", "plane"]),
    ("bricks", "brick walk (the default), for scale", None, []),
]
MODES = ["primary", "shade"]
KINDS = ["eye", "shadow", "secondary"]


def scene_files(tmp, names):
    """{name: path}: SPD scenes from ../shared, the dissertation's from gen-scenes into tmp."""
    out, want_diss = {}, [n for n in names if n not in SPD]
    if want_diss:
        folder = os.path.join(tmp, "scenes")
        subprocess.run([sys.executable, os.path.join(sr.ROOT, "scripts", "experiments", "gen-scenes"), "--out", folder],
                       check=True, capture_output=True)
        for n in want_diss:
            path = os.path.join(folder, n + ".nff")
            if not os.path.exists(path):
                raise SystemExit(f"experiments variants: gen-scenes wrote no {n}.nff (have: "
                                 f"{', '.join(sorted(f[:-4] for f in os.listdir(folder)))})")
            out[n] = path
    for n in names:
        if n in SPD:
            out[n] = os.path.join(sr.SHARED, "scenes", "spd", n + ".nff")
    return out


class Runner:
    def __init__(self, tmp, res):
        self.tmp, self.res, self.n = tmp, res, 0

    def run(self, name, path, mode, opts, tag):
        """One run: (derived row, output file to compare) or raises."""
        self.n += 1
        stats = os.path.join(self.tmp, f"{tag}.json")
        out = os.path.join(self.tmp, f"{tag}.exr")
        hits = os.path.join(self.tmp, f"{tag}.bin")
        spd = name in SPD
        cmd = [sr.BINARY, path, "--mode", mode, "-q", "--no-progress", "--threads", "1", "--preview", "none",
               "--exr-compression", "none", "-o", out, "--stats", stats]
        if spd:
            cmd += ["--res", self.res] + (["--spd"] if mode == "shade" else [])
        else:
            # The dissertation's scenes at 4 times their 256 x 160 a side: at their own size a
            # run traces for 10-100 ms, too little to time on a shared machine.
            cmd += ["--res", DISSERTATION_RES]
        if mode == "primary":
            cmd += ["--hits", hits]
        cmd += opts
        st, err = sr.run(cmd, stats, 1800)
        if st is None:
            raise SystemExit(f"experiments variants: {' '.join(shlex.quote(c) for c in cmd)}: {err}")
        return derive(st), (hits if mode == "primary" else out)


def derive(st):
    i = st["intersections"]
    rays = st["rays"]["total"]
    row = dict(trace_s=st["time"]["trace_s"], bytes=st["bytes"], rays=rays, attempted=i["attempted"],
               avoided=i["avoided"], objects_per_ray=i["attempted"] / rays if rays else 0.0)
    kinds = st.get("per_kind", {})
    row["skipped_by_marks"] = sum(k.get("skipped_by_marks", 0) for k in kinds.values())
    row["steps"] = sum(k.get("steps", 0) for k in kinds.values())
    row["cell_levels_per_ray"] = sum(k.get("cell_levels", 0) for k in kinds.values()) / rays if rays else 0.0
    for k in KINDS:
        d = kinds.get(k, {})
        n = d.get("rays", 0)
        row[f"{k}_rays"] = n
        row[f"{k}_objects_per_ray"] = d.get("attempted", 0) / n if n else None
        row[f"{k}_avoided_per_ray"] = d.get("avoided", 0) / n if n else None
    return row


def same_output(a, b, mode):
    if mode == "primary":
        return filecmp.cmp(a, b, shallow=False)
    return sr.exr_equal(a, b)


def measure(a, runner, files):
    """Every configuration on every scene and mode; rows for the CSV. A cell keeps its least
    trace time; its check compares its first round's output with the reference's."""
    rows = []
    for name, path in files.items():
        for mode in MODES:
            runs, outs = {}, {}
            for rnd in range(a.repeat):
                for key, label, section, opts in (CONFIGS if rnd % 2 == 0 else CONFIGS[::-1]):
                    got, out = runner.run(name, path, mode, opts, f"{name}-{mode}-{key}-{rnd}")
                    runs.setdefault(key, []).append(got)
                    outs.setdefault(key, out)
                    print(f"[{time.time() - a.started:6.0f} s] {name} {mode} {key}: trace {got['trace_s']:.3f} s, "
                          f"{got['bytes'] / 1e6:.2f} MB, {got['objects_per_ray']:.2f} objects/ray", flush=True)
            ref = min(runs["array"], key=lambda r: r["trace_s"])
            for key, label, section, opts in CONFIGS:
                r = dict(min(runs[key], key=lambda x: x["trace_s"]))
                r["check"] = ("reference" if key == "array" else
                              "identical" if same_output(outs["array"], outs[key], mode) else "DIFFERS")
                r.update(scene=name, mode=mode, config=key, section=section or "", label=label,
                         time_ratio=r["trace_s"] / ref["trace_s"] if ref["trace_s"] > 0 else None,
                         bytes_ratio=r["bytes"] / ref["bytes"] if ref["bytes"] else None,
                         command=" ".join(shlex.quote(c) for c in
                                          ["build/set_mpi", os.path.basename(path), "--mode", mode] + opts))
                rows.append(r)
            for f in os.listdir(runner.tmp):
                if f.startswith(f"{name}-{mode}-"):
                    os.remove(os.path.join(runner.tmp, f))
    return rows


FIELDS = ["scene", "mode", "config", "section", "check", "trace_s", "time_ratio", "bytes", "bytes_ratio", "rays",
          "attempted", "avoided", "skipped_by_marks", "steps", "objects_per_ray", "cell_levels_per_ray"] + \
         [f"{k}_{x}" for k in KINDS for x in ("rays", "objects_per_ray", "avoided_per_ray")] + ["command"]


def fmt(x, spec=".2f"):
    return "" if x is None or x == "" else format(x, spec)


def geo(xs):
    xs = [x for x in xs if x]
    return math.exp(sum(math.log(x) for x in xs) / len(xs)) if xs else None


def span(xs, spec=".2f"):
    xs = [x for x in xs if x is not None]
    return f"{min(xs):{spec}}-{max(xs):{spec}}" if xs else "-"


def plot(plt, rows, keys, title, path):
    """Per scene, the variants' time (whole shading) and memory against the reference."""
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
    width = 0.8 / len(keys)
    for ax, metric, name in ((axes[0], "time_ratio", "trace time (whole shading) / reference"),
                             (axes[1], "bytes_ratio", "memory (bytes) / reference")):
        for i, key in enumerate(keys):
            vals = []
            for s in scenes:
                got = [r for r in rows if r["scene"] == s and r["config"] == key and r["mode"] == "shade"]
                vals.append(got[0][metric] if got and got[0][metric] else float("nan"))
            ax.bar([x + i * width for x in range(len(scenes))], vals, width,
                   label=next(c[1] for c in CONFIGS if c[0] == key))
        ax.axhline(1.0, color="black", lw=0.8)
        ax.set_xticks([x + width * (len(keys) - 1) / 2 for x in range(len(scenes))])
        ax.set_xticklabels(scenes, rotation=45, ha="right", fontsize=8)
        ax.set_ylabel(name)
        ax.set_yscale("log")
        ax.grid(axis="y", alpha=0.3, which="both")
    axes[0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def table(rows, keys):
    lines = ["| scene | variant | time / ref, eye rays | time / ref, whole shading | memory / ref | MB | "
             "objects / ray (shading) | deleted or avoided / ray: eye, shadow, secondary | quadtree levels / ray | "
             "check |", "|---|---|---:|---:|---:|---:|---:|---|---:|---|"]
    for s in dict.fromkeys(r["scene"] for r in rows):
        for key in ["array"] + keys:
            p = [r for r in rows if r["scene"] == s and r["config"] == key and r["mode"] == "primary"]
            h = [r for r in rows if r["scene"] == s and r["config"] == key and r["mode"] == "shade"]
            if not p or not h:
                continue
            p, h = p[0], h[0]
            avd = ", ".join(fmt(h[f"{k}_avoided_per_ray"]) or "-" for k in KINDS)
            check = p["check"] if p["check"] not in ("identical", "reference") else h["check"]
            lines.append(f"| {s} | {key} | {fmt(p['time_ratio'])} | {fmt(h['time_ratio'])} | {fmt(h['bytes_ratio'])} | "
                         f"{h['bytes'] / 1e6:.2f} | {fmt(h['objects_per_ray'])} | {avd} | "
                         f"{fmt(h['cell_levels_per_ray'], '.1f')} | {check} |")
    return lines


def ratios(rows, key, metric, mode="shade"):
    return [r[metric] for r in rows if r["config"] == key and r["mode"] == mode and r[metric]]


def section_85(rows, png):
    out = ["## 8.5: one object list per slice, and a quadtree per slice", "",
           "**The dissertation expects** (8.5): slice-object-lists need O(N) memory, no cells, and by Theorem 4 "
           "a slower image than with cells (a ray tests what the whole slice lists at every crossing, where a "
           "cell narrows it to what lies near the crossing). A quadtree over a slice's cells saves the room of "
           "the empty cells, and costs the descent to a cell on every lookup, growing with the tree's height: "
           "less memory where many cells are empty, a slower image.", "",
           f"`--cell-store list` is exactly `--cell-size count --cells 1` (a named alias, `--help` says so); "
           "`--cell-store quadtree` builds the quadtree over each slice's cells as built.", ""]
    out += table(rows, ["list", "quadtree"]) + ["", f"![8.5: time and memory against the cell array]({png})", ""]
    lt, lb = ratios(rows, "list", "time_ratio"), ratios(rows, "list", "bytes_ratio")
    qt, qb = ratios(rows, "quadtree", "time_ratio"), ratios(rows, "quadtree", "bytes_ratio")
    ql = [r["cell_levels_per_ray"] for r in rows if r["config"] == "quadtree" and r["mode"] == "shade"]
    same_obj = all(abs(a["objects_per_ray"] - b["objects_per_ray"]) < 1e-9
                   for a in rows for b in rows if a["config"] == "quadtree" and b["config"] == "array"
                   and a["scene"] == b["scene"] and a["mode"] == b["mode"])
    n = len(lt)
    both_q = sum(1 for r in rows if r["config"] == "quadtree" and r["mode"] == "shade" and r["bytes_ratio"]
                 and r["bytes_ratio"] < 1 and r["time_ratio"] > 1)
    out += ["**Reading.** " +
            f"One list per slice takes less memory than the array on {sum(x < 1 for x in lb)} of {n} scenes "
            f"({span(lb)}) and more time on {sum(x > 1 for x in lt)} of {n} ({span(lt)}, geometric mean "
            f"{fmt(geo(lt))}), as expected: the saving is the per-cell offsets, small beside the lists and faces, "
            "and every crossing reads the whole slice's list (Theorem 4's argument shows in the faces read, not "
            "in the tests: a face is tested only where the crossing lies on it, so the objects per ray are the "
            f"array's). The quadtree takes {span(qb)} of the array's memory (less on {sum(x < 1 for x in qb)} of "
            f"{len(qb)}) and {span(qt)} of its time (geometric mean {fmt(geo(qt))}; slower on "
            f"{sum(x > 1 for x in qt)}), descending {span(ql, '.1f')} levels a ray"
            + ("; the same objects per ray as the array on every scene" if same_obj else "") +
            f". Both halves of the expectation hold together on {both_q} of {len(qb)} scenes: it saves memory "
            "only where most cells are empty, and where it is not slower its descent is hidden by the walk's "
            "other costs or by the noise between runs (several percent on this machine).", ""]
    return out


# 8.6 runs PARALLEL_SET's request scheme at np TREE_NP with merged roles (every rank a PU, so a
# PU's group can be the whole cube), each P and L against P = 1 (no tree).
TREE_NP = 8
TREE_P = [2, 4, 8]
TREE_L = [0, 16, 64]
TREE_SPD = ["balls", "gears", "mount", "tetra"]
TREE_DISSERTATION = ["ec-96", "ec-384", "ec-450"]
# The iPSC/2 of the model (src/dist/ipsc_model.cpp, docs/ipsc-model.md): a message's start-up,
# its cost per byte, and a test (40 flops at 0.1 MFLOPS), for the per-ray latency below.
IPSC2_MESSAGE_S, IPSC2_BYTE_S, IPSC2_TEST_S = 350e-6, 1 / 2.8e6, 40 / 0.1e6
CANDIDATE_BYTES, JOB_BYTES = 8, 24 + 48  # a Candidate; a message header and a TestJob


def here_costs():
    """This machine's message, byte and test costs as scripts/check/model-check last measured
    them (docs/results/ipsc-model-validation.md: the ping-pong and the cached scheme's fitted
    test), with where they come from; None if that report is missing."""
    import re
    path = os.path.join(sr.ROOT, "docs", "results", "ipsc-model-validation.md")
    try:
        text = open(path).read()
    except OSError:
        return None
    msg = re.search(r"ping-pong: ([0-9.]+) us each, ([0-9.]+) ns per byte", text)
    test = re.search(r"\*\*cached\*\*:.*?Test ([0-9.]+) ns", text)
    if not msg or not test:
        return None
    return (float(msg.group(1)) * 1e-6, float(msg.group(2)) * 1e-9, float(test.group(1)) * 1e-9,
            f"{msg.group(1)} us a message, {test.group(1)} ns a test: docs/results/ipsc-model-validation.md")


def tree_configs():
    out = [("off", 1, None)]
    for p in TREE_P:
        for l in TREE_L:
            out.append((f"P {p}, L {l}", p, l))
    return out


def measure_tree(a, files, tmp, res):
    """8.6 on the scenes it concerns: every (P, L) against P 1; rows for the CSV."""
    rows = []
    for name, path in files.items():
        best, outs = {}, {}
        for rnd in range(a.repeat):
            configs = tree_configs() if rnd % 2 == 0 else tree_configs()[::-1]
            for label, p, l in configs:
                tag = os.path.join(tmp, f"tree-{name}-{p}-{l}-{rnd}")
                prefix, env = sr.mpirun(TREE_NP)
                cmd = prefix + [sr.BINARY, path, "--mode", "shade", "-q", "--no-progress", "--preview", "none",
                                "--exr-compression", "none", "-o", tag + ".exr", "--stats", tag + ".json",
                                "--roles", "merged", "--scheme", "requests", "--model", "ipsc2"]
                if name in SPD:
                    cmd += ["--spd", "--res", res]
                if p > 1:
                    cmd += ["--intersect-tree", f"{p},{l}"]
                st, err = sr.run(cmd, tag + ".json", 1800, env)
                if st is None:
                    raise SystemExit(f"experiments variants: {' '.join(shlex.quote(c) for c in cmd)}: {err}")
                m = st["mpi"]
                per = m["per_rank"]
                rays = st["rays"]["total"]
                jobs = sum(r.get("tree_jobs", 0) for r in per)
                row = dict(scene=name, config=label, p=p, l=l if l is not None else "", trace_s=st["time"]["trace_s"],
                           wall_s=st["wall_s"], rays=rays, messages_per_ray=m["messages"] / rays if rays else 0,
                           tree_jobs=jobs, candidates_per_job=(sum(r.get("tree_candidates", 0) for r in per) / jobs
                                                               if jobs else 0),
                           tests=sum(r.get("tests", 0) for r in per), model_s=m["model"]["this_run_s"],
                           command=" ".join(shlex.quote(os.path.basename(c) if c == path else c) for c in cmd[len(prefix):]))
                print(f"[{time.time() - a.started:6.0f} s] 8.6 {name} {label}: trace {row['trace_s']:.3f} s, "
                      f"{jobs} jobs, {row['candidates_per_job']:.1f} candidates/job", flush=True)
                outs.setdefault(label, tag + ".exr")
                if label not in best or row["trace_s"] < best[label]["trace_s"]:
                    best[label] = row
        ref = best["off"]
        for label, p, l in tree_configs():
            r = best[label]
            r["check"] = "reference" if p == 1 else ("identical" if sr.exr_equal(outs["off"], outs[label])
                                                     else "DIFFERS")
            r["time_ratio"] = r["trace_s"] / ref["trace_s"]
            r["model_ratio"] = r["model_s"] / ref["model_s"] if ref["model_s"] else None
            rows.append(r)
        for f in os.listdir(tmp):
            if f.startswith(f"tree-{name}-"):
                os.remove(os.path.join(tmp, f))
    return rows


TREE_FIELDS = ["scene", "config", "p", "l", "check", "trace_s", "time_ratio", "wall_s", "model_s", "model_ratio",
               "rays", "messages_per_ray", "tree_jobs", "candidates_per_job", "tests", "command"]


def latency_gain(n, p, message_s, byte_s, test_s):
    """One ray's list of n candidates: the time to its nearest hit tested alone, over the time
    with a group of p (the root sends p - 1 shares one after another, tests its own, and the
    hit comes back up log2 p levels of one message each)."""
    alone = n * test_s
    share = math.ceil(n / p)
    send = (p - 1) * (message_s + (JOB_BYTES + CANDIDATE_BYTES * share) * byte_s)
    reduce = math.log2(p) * (message_s + 40 * byte_s)
    return alone / (send + share * test_s + reduce)


def break_even(p, message_s, byte_s, test_s):
    """The least list length at which a group of p answers a ray sooner than one PU."""
    for n in range(1, 1 << 20):
        if latency_gain(n, p, message_s, byte_s, test_s) > 1:
            return n
    return None


def tree_plot(plt, rows, path):
    """Per L (columns): the trace time (top) and the iPSC/2 model's time (bottom) against P,
    each scene a line, relative to no tree."""
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    fig, axes = plt.subplots(2, len(TREE_L), figsize=(4.2 * len(TREE_L), 6.4), sharex=True, squeeze=False)
    for col, l in enumerate(TREE_L):
        for row, (metric, name) in enumerate((("time_ratio", f"trace time / no tree (np {TREE_NP}, here)"),
                                              ("model_ratio", "iPSC/2 model / no tree"))):
            ax = axes[row][col]
            for s in scenes:
                pts = sorted((r["p"], r[metric]) for r in rows if r["scene"] == s and r["l"] == l and r[metric])
                if pts:
                    ax.plot([1] + [x for x, _ in pts], [1.0] + [y for _, y in pts], marker="o", lw=1, label=s)
            ax.axhline(1.0, color="black", lw=0.8)
            ax.set_xscale("log", base=2)
            ax.grid(alpha=0.3)
            if row == 0:
                ax.set_title(f"lists longer than L = {l} shared")
            if row == 1:
                ax.set_xlabel("P (PUs testing one list)")
            if col == 0:
                ax.set_ylabel(name)
    axes[0][0].legend(fontsize=7)
    fig.suptitle("8.6: a subcube of PUs testing each long candidate list")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def section_86(rows, png, here_costs):
    out = ["## 8.6: a binary tree of processors for the intersections", "",
           "**The dissertation expects** (8.6): with p leaf processors testing one ray's candidates at once "
           "and the interior nodes keeping the nearer hit of their two sons, the nearest hit is found in O(log p) "
           "after the tests, and the next ray's tests can start while the results move up (pipelining).", "",
           f"`--intersect-tree P[,L]` (`mpirun --scheme requests`): a PU hands a window's candidate list longer "
           "than L to the subcube of up to P PU ranks around it (the ranks sharing its rank bits above the low "
           "log2 P; fewer where that subcube holds a host or an AU); each tests every P-th candidate from near to "
           "far, and the hits reduce along the subcube's links (a binomial tree: every step one link), ties to "
           "the lower id. Exact (the node tests and `cli_chapter8_variants` compare with one process); pipelined "
           "as the dissertation asks, since a PU's other rays go on while one waits for its group. Here at np "
           f"{TREE_NP} with merged roles (every rank a PU), each (P, L) against no tree, `--model ipsc2` on every run; "
           "the whole shading (`--mode shade`), the SPD scenes at 128 x 128 with `--spd`, the dissertation's at their "
           "256 x 160; least trace time of the rounds, the image compared with no tree's.",
           ""]
    out += ["| scene | config | trace / no tree | iPSC/2 model / no tree | messages / ray | windows shared | "
            "candidates / window shared | check |", "|---|---|---:|---:|---:|---:|---:|---|"]
    for r in rows:
        out.append(f"| {r['scene']} | {r['config']} | {fmt(r['time_ratio'])} | {fmt(r['model_ratio'])} | "
                   f"{r['messages_per_ray']:.3f} | {r['tree_jobs']} | {fmt(r['candidates_per_job'], '.1f')} | "
                   f"{r['check']} |")
    out += ["", f"![8.6: time against P]({png})", ""]
    # Per ray: when a group answers one list sooner than its PU alone.
    lat = ["| machine | " + " | ".join(f"P {p}: break-even n" for p in TREE_P) + " | gain at n = 64, P 4 |",
           "|---|" + "---:|" * (len(TREE_P) + 1)]
    machines = [("iPSC/2 (the model: 350 us a message, 400 us a test)", IPSC2_MESSAGE_S, IPSC2_BYTE_S, IPSC2_TEST_S)]
    if here_costs:
        machines.append(("this machine (" + here_costs[3] + ")",) + tuple(here_costs[:3]))
    for label, msg, byte, test in machines:
        lat.append(f"| {label} | " + " | ".join(str(break_even(p, msg, byte, test)) for p in TREE_P) +
                   f" | {latency_gain(64, 4, msg, byte, test):.2f} |")
    out += ["Per ray (latency: the root sends P - 1 shares one after another, tests its own, and the hit comes "
            "back up log2 P levels of one message each), the list length n beyond which a group answers sooner "
            "than one PU:", ""] + lat + [""]
    every = [r for r in rows if r["p"] > 1 and r["l"] == 0 and r["tree_jobs"]]
    few = [r for r in rows if r["p"] > 1 and r["l"] != 0]
    ref_mpr = [r["messages_per_ray"] for r in rows if r["p"] == 1]
    # Runs that shared nothing show how far the model moves by itself: the on-demand dealing
    # gives the busiest rank a different load from run to run.
    idle = [r["model_ratio"] for r in rows if r["p"] > 1 and not r["tree_jobs"] and r["model_ratio"]]
    floor = min(idle) if idle else 0.95
    model_gain = sorted({r["scene"] for r in rows if r["p"] > 1 and r["tree_jobs"] and r["model_ratio"]
                         and r["model_ratio"] < min(0.95, floor)})
    out += ["**Reading.** " +
            (f"With L 0 (every window with candidates shared: {span([r['candidates_per_job'] for r in every], '.1f')} "
             f"candidates a window) the tree takes {span([r['time_ratio'] for r in every])} of the time without it "
             f"here, more the larger P, as the messages grow from {span(ref_mpr, '.3f')} a ray to "
             f"{span([r['messages_per_ray'] for r in every], '.2f')}. " if every else "") +
            (f"With L 16 or 64 few windows are that long (0-{max(r['tree_jobs'] for r in few)} in a run), and "
             f"the times ({span([r['time_ratio'] for r in few])}) are those of no tree within this machine's noise. "
             if few else "") +
            (f"The iPSC/2 model moves by {span(idle)} on runs that shared nothing (the dealing of start rays "
             "changes the busiest rank's load from run to run), so only gains beyond that count: " if idle else "") +
            (f"there, where a test (400 us) costs more than a message (350 us), the tree gains on "
             f"{', '.join(model_gain)}. " if model_gain else "by that measure the model has the tree gain on no "
             "scene of these runs, whose lists are short. ") +
            "Per ray the dissertation's expectation holds where a test costs about a message or more, as on the "
            f"iPSC/2 (a group of 2 answers sooner from {break_even(2, IPSC2_MESSAGE_S, IPSC2_BYTE_S, IPSC2_TEST_S)} "
            f"candidates, of 4 from {break_even(4, IPSC2_MESSAGE_S, IPSC2_BYTE_S, IPSC2_TEST_S)}); here a test "
            "costs tens of nanoseconds beside a message's microsecond, so only lists of dozens to hundreds would "
            "gain, and SET's windows list a few objects, as the extents' faces are checked against each crossing "
            "before they are listed. So it pays for long lists on a machine of slow tests and fast messages, and "
            "not for SET's short lists on this one.", ""]
    return out


def section_88(rows, png):
    out = ["## 8.8: unmarking the extents", "",
           "**The dissertation expects** (8.8): a ray that deletes each object it has tested from a scratch "
           "copy (SC) of the lists, the original (OC) copied back after it, needs no mailbox lookup, and each "
           "processor keeps its own copy, so rays trace in parallel; but \"the overhead of unmarking also would "
           "slow down the image generation process\".", "",
           "`--repeat-check unmark` (the slice walk; the brick walk and packets keep their mailboxes): each "
           "thread's TraceContext holds its scratch copy; deleting an object writes a deleted marker at each of "
           "its entries (an occurrence index, object to entries, built with the slices) and copying back "
           "rewrites those entries only, which leaves the copy equal to the original as a whole copy would. "
           "`avoided` counts the deleted entries the walk meets; the mailbox's counts the repeats it caught "
           "after the face test, so the two counts differ while the tests made are the same (a unit test checks "
           "that they are equal).", ""]
    out += table(rows, ["unmark"]) + ["", f"![8.8: time and memory against the mailbox]({png})", ""]
    ut, ub = ratios(rows, "unmark", "time_ratio"), ratios(rows, "unmark", "bytes_ratio")
    ue = ratios(rows, "unmark", "time_ratio", mode="primary")
    n = len(ut)
    out += ["**Reading.** " +
            f"Unmarking takes {span(ut)} of the mailbox's time on the whole shading (geometric mean {fmt(geo(ut))}, "
            f"slower on {sum(x > 1 for x in ut)} of {n} scenes) and {span(ue)} on eye rays alone (geometric mean "
            f"{fmt(geo(ue))}), at {span(ub)} of its memory (the occurrence index and one scratch copy; every further "
            "thread adds a copy). " +
            ("The expectation holds: the deletions and the copying back cost more than the mailbox's one lookup "
             "a candidate." if geo(ut) and geo(ut) > 1.02 else
             "The expectation does not hold here: the deletions cost no more than the lookups they replace."
             if geo(ut) and geo(ut) < 0.98 else
             "Within 2% of the mailbox in the geometric mean: the deletions cost about what the lookups they "
             "replace cost, so the expected slowdown is not seen at this resolution, while the memory is."), ""]
    return out


# Lemma 38's model: a plane mark's decision is a dot product and a comparison, about 10 flops
# (0.1 ms on the iPSC/2's 0.1 MFLOPS node).
MARK_FLOPS, IPSC2_FLOP_S = 10, 1 / 0.1e6


def section_lemma38(rows):
    out = ["## 8.7.1: Lemma 38, the parallel merge of the plane marks (in the model)", "",
           "**The dissertation proposes** (8.7.1): the candidate list L of a crossing, which Lemma 37 merges "
           "serially from the two slices' marked lists in O(n1 + n2), found instead by m processors at once, one "
           "object each deciding from its two marks whether it stays, the survivors combined in a binary tree in "
           "O(log m), \"with the help of a special purpose VLSI chip\".", "",
           "**Not emulated, modelled.** Our plane marks (`--marking plane`) are the exact, continuous form of "
           "the 1T/2T/12T cells: each candidate's decision is made at the crossing itself, one candidate at a "
           "time as the walk meets it (set/marks.h), so there are no two marked lists to merge, and a rank per "
           "object would trade one decision of a few nanoseconds for messages of a microsecond. What the runs "
           "give is how many decisions a ray makes (`skipped_by_marks` + the tests of marked objects), which bounds "
           "the list of any one crossing from above; the model prices the serial and the parallel form of a merge "
           "of that length, "
           f"a decision at {MARK_FLOPS} flops: on the iPSC/2's nodes (a combine level one message, 350 us) and on "
           "the chip the lemma has in mind (a combine level one decision).", "",
           "| scene | decisions / ray (n) | slices crossed / ray | serial merge of n, iPSC/2 us | "
           "Lemma 38 over n nodes, iPSC/2 us | Lemma 38 on a chip, speed-up |", "|---|---:|---:|---:|---:|---:|"]
    dec_s = MARK_FLOPS * IPSC2_FLOP_S
    gains = []
    for r in rows:
        if r["config"] != "plane" or r["mode"] != "shade" or not r["rays"]:
            continue
        # A ray's decisions as one crossing's list: an upper bound on the lists Lemma 37 merges
        # (a ray makes them over all the crossings it meets), so the most Lemma 38 could gain.
        decisions = r["attempted"] + r["skipped_by_marks"]
        n = decisions / r["rays"]
        serial = n * dec_s
        levels = math.ceil(math.log2(n)) if n > 1 else 0
        nodes = dec_s + levels * IPSC2_MESSAGE_S
        chip = n / (1 + levels) if n else 0
        gains.append((r["scene"], n, serial / nodes if nodes else 0, chip))
        out.append(f"| {r['scene']} | {n:.2f} | {r['steps'] / r['rays']:.1f} | "
                   f"{serial * 1e6:.0f} | {nodes * 1e6:.0f} | {chip:.2f} |")
    if gains:
        out += ["", "**Reading.** " +
                f"A ray decides {span([g[1] for g in gains])} candidates on these scenes, over "
                "all its crossings: the lists Lemma 37 merges are shorter still, because the cells (and here the "
                "face check) leave few objects at a crossing. Even taking a ray's decisions as one list, "
                f"over the iPSC/2's nodes the parallel form is {span([g[2] for g in gains])} times as fast as the "
                "serial merge, a loss wherever it is below 1: a message per combine level costs more than the "
                f"decisions it spreads. On a chip it would gain {span([g[3] for g in gains])} times, never much, "
                "for the same reason: Lemma 38 pays only on lists far longer than SET's cells leave.", ""]
    return out


def read_rows(path):
    """A CSV this part wrote, with its numbers as numbers (for --replot)."""
    def value(v):
        if v == "":
            return None
        for kind in (int, float):
            try:
                return kind(v)
            except ValueError:
                pass
        return v
    with open(path) as f:
        return [{k: value(v) for k, v in row.items()} for row in csv.DictReader(f)]


def variants(a):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    a.started = time.time()
    if not os.path.exists(sr.BINARY):
        raise SystemExit(f"experiments variants: {sr.BINARY} is missing: build first (scripts/setup/build)")
    names = a.scenes.split(",") if a.scenes else (["balls", "ec-24"] if a.quick else SPD + DISSERTATION)
    if any(n in SPD for n in names) and not os.path.isdir(os.path.join(sr.SHARED, "scenes", "spd")):
        print(f"SKIP: {sr.SHARED}/scenes/spd not found (the SPD scenes live beside the project)")
        return 77
    res = a.res or ("64x64" if a.quick else "256x256")
    if a.quick:
        a.repeat = 1
    os.makedirs(a.out_dir, exist_ok=True)
    rows = tree_rows = None
    if a.replot:
        rows = read_rows(os.path.join(a.out_dir, "variants.csv"))
        tree_rows = read_rows(os.path.join(a.out_dir, "variants-tree.csv"))
        for r in tree_rows:
            r["l"] = "" if r["l"] is None else r["l"]
        runs_line = "Replotted from variants.csv and variants-tree.csv (`--replot`): "
    if rows is None:
        with tempfile.TemporaryDirectory() as tmp:
            files = scene_files(tmp, names)
            runner = Runner(tmp, res)
            rows = measure(a, runner, files)
            tree_names = [n for n in names if n in TREE_SPD + TREE_DISSERTATION] if a.scenes else \
                (["balls", "ec-96"] if a.quick else TREE_SPD + TREE_DISSERTATION)
            tree_files = scene_files(tmp, tree_names)
            tree_rows = measure_tree(a, tree_files, tmp, "32x32" if a.quick else "128x128") if tree_names else []
        runs_line = f"Runs: {runner.n} of set_mpi in {time.time() - a.started:.0f} s: "
        with open(os.path.join(a.out_dir, "variants.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=FIELDS, extrasaction="ignore")
            w.writeheader()
            w.writerows(rows)
        with open(os.path.join(a.out_dir, "variants-tree.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=TREE_FIELDS, extrasaction="ignore")
            w.writeheader()
            w.writerows(tree_rows)
    png85, png86, png88 = "variants-8.5.png", "variants-8.6.png", "variants-8.8.png"
    if tree_rows:
        tree_plot(plt, tree_rows, os.path.join(a.out_dir, png86))
    plot(plt, rows, ["list", "quadtree"], "8.5: one list per slice and a quadtree per slice, against the cell array",
         os.path.join(a.out_dir, png85))
    plot(plt, rows, ["unmark"], "8.8: unmarking against the mailbox", os.path.join(a.out_dir, png88))
    bad = [r for r in rows + tree_rows if r["check"] not in ("identical", "reference")]
    lines = [results_header.header("Chapter 8's variants, built and measured", binary=sr.BINARY).rstrip("\n"), "",
             runs_line + "every configuration on every scene, "
             f"eye rays (`--mode primary`) and the whole shading (`--mode shade`, `--spd` on the SPD scenes), one "
             f"thread, the least trace time of {a.repeat} round(s) in alternating order. SPD scenes at {res}, the "
             f"dissertation's (scripts/experiments/gen-scenes, docs/dissertation-scenes.md) at {DISSERTATION_RES}, 4 "
             "times their 256 x 160 a side, so that a run traces long enough to time. "
             "Ratios are against the slice walk's default, the cell array with the mailbox (`--walk slices`); "
             "memory is the `bytes` statistic; a check compares the hit map (eye rays) and the image (shading) "
             "with the reference's." + (" **--quick: a smoke check of the script, not results.**" if a.quick else ""),
             "", f"Checks: {len(rows) + len(tree_rows) - len(bad)} of {len(rows) + len(tree_rows)} identical or the "
             "reference.", ""]
    lines += section_85(rows, png85) + (section_86(tree_rows, png86, here_costs()) if tree_rows else []) + \
        section_88(rows, png88) + section_lemma38(rows)
    lines += ["All runs: `variants.csv` (one row a scene, mode and configuration, with per ray kind objects and "
              "avoided or deleted entries per ray, and the command line).", ""]
    with open(os.path.join(a.out_dir, "variants.md"), "w") as f:
        f.write("\n".join(lines))
    print(f"wrote {a.out_dir}/variants.md, variants.csv, variants-tree.csv and the plots; {len(bad)} not identical")
    return 1 if bad else 0


def add_parser(sub, default_out):
    p = sub.add_parser("variants", help="chapter 8's variants (8.5 cell stores, 8.6 intersection tree, 8.8 "
                                         "unmarking) against the slice walk's default")
    p.add_argument("--out-dir", default=default_out)
    p.add_argument("--repeat", type=int, default=2, help="rounds; the least trace time counts [2]")
    p.add_argument("--res", help="the SPD scenes' image size [256x256; 64x64 with --quick]")
    p.add_argument("--scenes", help="comma-separated: SPD names and gen-scenes names [" +
                   ",".join(SPD + DISSERTATION) + "]")
    p.add_argument("--quick", action="store_true", help="balls and ec-24 at 64x64, once: a smoke test")
    p.add_argument("--replot", action="store_true",
                   help="run nothing: rewrite the report and plots from --out-dir's variants.csv and variants-tree.csv")
    return p
