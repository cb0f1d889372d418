"""The heading of every file the scripts write into docs/results/: a title, the command line as
run (paths relative to the clone), the machine, the measured binary's `--version` line and the
date (UTC). A rerun overwrites the file, heading and all, so the file always says what made it.

As a module:  results_header.write(path, title, body, binary=...)  (or header(...) for the text)
From bash:    python3 scripts/lib/results_header.py --title T [--binary B] [--tool-version TEXT]
                  -- scripts/check/fuzz-nff 60      (prints the heading; the command follows --)
"""
import argparse
import datetime
import os
import platform
import shlex
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SHARED = os.path.join(os.path.dirname(ROOT), "shared")


def relative(arg):
    """A path under the clone relative to it, one in ../shared as ../shared/...; anything else as given."""
    head, eq, value = arg.partition("=") if arg.startswith("--") and "=" in arg else ("", "", arg)
    path = os.path.abspath(value)
    if os.path.isabs(value) or os.path.exists(value):
        for base in (ROOT, SHARED):
            if path == base or path.startswith(base + os.sep):
                value = os.path.relpath(path, ROOT)
                break
    return head + eq + value


def command(argv=None):
    """The command line as run: the script from the clone's root, then its arguments."""
    argv = list(sys.argv if argv is None else argv)
    return " ".join(shlex.quote(relative(a)) for a in argv)


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine():
    return f"{os.cpu_count()} cores ({cpu_model()}), {platform.system()} {platform.release()}"


def version(binary):
    """The first line of `binary --version`, or '?' if it does not run."""
    try:
        out = subprocess.run([binary, "--version"], capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        return "?"
    lines = (out.stdout or out.stderr).strip().splitlines()
    return lines[0] if out.returncode == 0 and lines else "?"


def today():
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d")


def header(title, binary=None, tool_version=None, argv=None):
    """The heading's text, ending in a blank line. binary: the set_mpi measured (its --version
    line is named); tool_version: the same for another tool (fuzz-nff's clang)."""
    lines = [f"# {title}", "", f"Command: `{command(argv)}`  ", f"Machine: {machine()}  "]
    if binary:
        lines.append(f"Binary: `{relative(binary)}` ({version(binary)})  ")
    if tool_version:
        lines.append(f"Tool: {tool_version}  ")
    lines += [f"Date: {today()} (UTC)", ""]
    return "\n".join(lines) + "\n"


def write(path, title, body, binary=None, tool_version=None):
    """Writes the heading and then body (a string) to path, replacing the file."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as f:
        f.write(header(title, binary, tool_version))
        f.write(body if body.endswith("\n") else body + "\n")


def main():
    ap = argparse.ArgumentParser(description="print the heading of a results file")
    ap.add_argument("--title", required=True)
    ap.add_argument("--binary")
    ap.add_argument("--tool-version")
    ap.add_argument("argv", nargs=argparse.REMAINDER, help="-- the command line as run")
    a = ap.parse_args()
    argv = a.argv[1:] if a.argv[:1] == ["--"] else a.argv
    sys.stdout.write(header(a.title, a.binary, a.tool_version, argv))


if __name__ == "__main__":
    main()
