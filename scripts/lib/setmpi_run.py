"""Shared helpers of the benchmark scripts (bench-mpi, bench-startup, mpi-matrix, ...): running set_mpi
alone or under mpirun, reading its statistics, describing the machine."""
import datetime
import json
import os
import platform
import resource
import subprocess
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# SETMPI_BUILD: another build folder (for example a copy kept while the sources change)
BUILD = os.environ.get("SETMPI_BUILD", os.path.join(ROOT, "build"))
BINARY = os.path.join(BUILD, "set_mpi")
EXR_EQUAL = os.path.join(BUILD, "exr_equal")
SHARED = os.path.join(ROOT, "..", "shared")


# Open MPI's shared-memory transport named: ob1 named spares trying the cm PML at start-up
# (docs/results/bench-startup-mpirun.md).
SHARED_MEMORY = [("pml", "ob1"), ("btl", "self,vader")]


def mpirun(np, mca=None):
    """The mpirun prefix for np ranks on this machine (oversubscribed; root allowed); mca None
    is SHARED_MEMORY, [] is Open MPI's own choice."""
    if mca is None:
        mca = SHARED_MEMORY
    env = os.environ.copy()
    if os.geteuid() == 0:
        env["OMPI_ALLOW_RUN_AS_ROOT"] = "1"
        env["OMPI_ALLOW_RUN_AS_ROOT_CONFIRM"] = "1"
    # mpirun's hwloc skips the PCI devices, as set_mpi's ranks do (scripts/run/mpirun-local).
    env.setdefault("HWLOC_COMPONENTS", "-pci,-linuxio")
    cmd = ["mpirun", "--oversubscribe", "-np", str(np)]
    if mca:
        for key, value in mca:
            cmd += ["--mca", key, value]
    return cmd, env


def machine_ticks():
    """(stolen, all) CPU ticks of the whole machine so far, from /proc/stat's first line (Linux;
    None elsewhere). Stolen: the time the hypervisor gave this virtual machine's CPUs to others."""
    try:
        with open("/proc/stat") as f:
            fields = [int(x) for x in f.readline().split()[1:]]
    except (OSError, ValueError):
        return None
    # user nice system idle iowait irq softirq steal (guest time is inside user already)
    return (fields[7] if len(fields) > 7 else 0), sum(fields[:8])


def run(cmd, stats_path, timeout, env=None):
    """Runs cmd; returns (statistics dict with "wall_s", "cpu_all_s" (the CPU of every process it
    made, added) and "stolen_share" (of the machine's CPU time while it ran; None where unknown)
    added, None) or (None, error text)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    ticks0 = machine_ticks()
    t0 = time.time()
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    except subprocess.TimeoutExpired:
        return None, f"over {timeout:g} s"
    wall = time.time() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    ticks1 = machine_ticks()
    if proc.returncode != 0:
        lines = [l for l in proc.stderr.strip().splitlines() if l.strip()]
        # set_mpi's own message, not the banner mpirun prints after it.
        ours = [l for l in lines if l.startswith("set_mpi: error") or " fatal: " in l]
        why = ours[0] if ours else (lines[-1] if lines else "")
        return None, f"exit {proc.returncode}: {why}" if why else f"exit {proc.returncode}"
    with open(stats_path) as f:
        stats = json.load(f)
    stats["wall_s"] = wall
    stats["cpu_all_s"] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    stats["stolen_share"] = None
    if ticks0 and ticks1 and ticks1[1] > ticks0[1]:
        stats["stolen_share"] = (ticks1[0] - ticks0[0]) / (ticks1[1] - ticks0[1])
    return stats, None


def wall_time(cmd, env=None):
    """The wall seconds of a command that must succeed, its output discarded."""
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def exr_equal(a, b):
    return subprocess.run([EXR_EQUAL, a, b], capture_output=True).returncode == 0


def machine():
    model = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{os.cpu_count()} cores ({model}), {platform.system()} {platform.release()}"


def today():
    return datetime.date.today().isoformat()
