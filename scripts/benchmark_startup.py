"""Time dlcc's start-up and the whole process of the paper's task, each in a fresh interpreter.

Commands, each run as a child process (``python -m dlcc.cli`` from the tree's folder, so the
tree's own package is imported):

- ``python``: ``python -c pass``, the interpreter alone, for reference;
- ``deps``: ``python -c "import numpy, pinocchio, scipy.sparse, clarabel, scipy.integrate,
  scipy.interpolate, yaml, xacro"``, the packages the paper's task's process imports (the LPs, the
  verification's solve_ivp and splines, the task file, the xacro model): the least a whole process can
  take whatever dlcc does;
- ``import``: ``python -c "import dlcc"``;
- ``help``: ``dlcc --help``; ``solve_help``: ``dlcc solve --help``;
- ``solve``: ``dlcc solve models/puma_track.urdf.xacro tasks/puma_shoulder_origin.yaml --out DIR
  --no-plots --no-html`` (the paper's task in its feasible reading, with its verification);
- ``solve_figures``: the same with the PNG figures and the Meshcat page.

Reports the median, least and largest wall time over --runs runs, and the median CPU time of the
child (user + system; less disturbed than the wall time when other jobs share the machine);
``medians_s`` repeats each tree's median wall times in one place. With several --tree folders
(e.g. an export of an older commit, then this one) the runs interleave command by command, so a busy
machine slows every tree alike, and ``ratios`` gives each tree's median wall time over the first
tree's. One JSON object goes to stdout, progress to stderr.

With PYTHONDONTWRITEBYTECODE set, no process writes dlcc's bytecode, so each compiles dlcc's modules
again (about 0.1 s of the paper's task); --compile writes each tree's bytecode first (``python -m
compileall``, into its ``__pycache__`` folders), as an ordinary install has it.

Usage:
    python scripts/benchmark_startup.py [--runs 5] [--warmup 1] [--tree DIR ...] [--only NAME ...] [--compile]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MODEL, TASK = "models/puma_track.urdf.xacro", "tasks/puma_shoulder_origin.yaml"
EXPECTED = re.compile(r"payload 2\.8635 kg after \d+ iterations")
DEPENDENCIES = ("numpy", "pinocchio", "scipy.sparse", "clarabel", "scipy.integrate", "scipy.interpolate", "yaml",
                "xacro")


def commands(out: str) -> dict[str, list[str]]:
    cli = ["-m", "dlcc.cli"]
    solve = [*cli, "solve", MODEL, TASK, "--out", out]
    return {
        "python": ["-c", "pass"],
        "deps": ["-c", f"import {', '.join(DEPENDENCIES)}"],
        "import": ["-c", "import dlcc"],
        "help": [*cli, "--help"],
        "solve_help": [*cli, "solve", "--help"],
        "solve": [*solve, "--no-plots", "--no-html"],
        "solve_figures": solve,
    }


def run_once(python: str, tree: Path, args: list[str]) -> tuple[float, float, str]:
    """Wall and CPU time [s] of one child process, and its standard output."""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run([python, *args], cwd=tree, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(args)} in {tree} exited with {done.returncode}:\n{done.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, done.stdout


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--runs", type=int, default=5, help="timed runs per command and tree (default 5)")
    p.add_argument("--warmup", type=int, default=1, help="untimed runs first (default 1)")
    p.add_argument("--tree", type=Path, action="append", default=None,
                   help="a dlcc source tree (repeatable; default: this one); the first is the reference")
    p.add_argument("--only", nargs="+", default=None, help="the commands to time (default: all)")
    p.add_argument("--python", default=sys.executable, help="interpreter (default: this one)")
    p.add_argument("--compile", action="store_true",
                   help="write each tree's bytecode first (python -m compileall), as an install without "
                        "PYTHONDONTWRITEBYTECODE has it")
    args = p.parse_args(argv)
    trees = [t.resolve() for t in (args.tree or [ROOT])]
    if args.compile:
        for t in trees:
            subprocess.run([args.python, "-m", "compileall", "-q", str(t / "dlcc")], check=True)
    started, load_before = time.perf_counter(), os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="dlcc_startup_") as tmp:
        cmds = commands(str(Path(tmp) / "out"))
        names = args.only or list(cmds)
        unknown = set(names) - set(cmds)
        if unknown:
            p.error(f"unknown command(s) {sorted(unknown)}; choose from {list(cmds)}")
        wall = {(t, n): [] for t in trees for n in names}
        cpu = {(t, n): [] for t in trees for n in names}
        for k in range(args.warmup + args.runs):
            for n in names:
                for t in trees:
                    w, c, out = run_once(args.python, t, cmds[n])
                    if n.startswith("solve") and n != "solve_help" and not EXPECTED.search(out):
                        raise RuntimeError(f"{n} in {t} did not print {EXPECTED.pattern!r}:\n{out}")
                    if k >= args.warmup:
                        wall[t, n].append(w)
                        cpu[t, n].append(c)
                    print(f"{'warm-up' if k < args.warmup else f'run {k - args.warmup + 1}'} {n} {t}: "
                          f"{w:.3f} s", file=sys.stderr)

    def stats(t, n):
        return {"median_s": statistics.median(wall[t, n]), "min_s": min(wall[t, n]), "max_s": max(wall[t, n]),
                "cpu_median_s": statistics.median(cpu[t, n]), "runs_s": wall[t, n]}

    report = {
        "machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                    "platform": platform.platform(), "load_average_before": load_before, "load_average": os.getloadavg(),
                    # when set, every process compiles dlcc's own modules again (tens of ms)
                    "PYTHONDONTWRITEBYTECODE": os.environ.get("PYTHONDONTWRITEBYTECODE")},
        "settings": {"runs": args.runs, "warmup": args.warmup, "interpreter": args.python, "compiled": args.compile,
                     "commands": {n: " ".join(cmds[n]) for n in names}},
        "medians_s": {str(t): {n: statistics.median(wall[t, n]) for n in names} for t in trees},
        "trees": {str(t): {n: stats(t, n) for n in names} for t in trees},
        "wall_s": time.perf_counter() - started,
    }
    if len(trees) > 1:
        ref = trees[0]
        report["ratios"] = {str(t): {n: statistics.median(wall[t, n]) / statistics.median(wall[ref, n])
                                     for n in names} for t in trees[1:]}
    print(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
