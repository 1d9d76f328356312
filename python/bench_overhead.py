"""The Python path's overhead over the CLI on the default run (issue #30's
target: below 5 % of the wall time), measured as a user meets it: a fresh
process each time, interpreter start and imports included.

    python python/bench_overhead.py [--repeats N] [--cli PATH] [SCENARIO]

with the wheel installed in this Python and the CLI at --cli (default
$DRILLSIM_BIN, else `drillsim` on PATH). Each repeat runs, in turn:

- cli:    drillsim --quiet run [SCENARIO] --out DIR
- py-out: python -c 'ds.run(scenario, out=DIR)'  (the same files written)
- py:     python -c 'ds.run(scenario)'           (NumPy arrays, no files)

and times each child's wall clock and CPU (user + system, of the child
alone: less sensitive to other load on the machine than the wall clock);
the Python children also time their call alone (load + run, inside the
process: what a notebook pays per run, without the interpreter's start and
the import of numpy, which a session pays once).
The order rotates from one repeat to the next; the medians are compared.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Dict, List, Optional, Tuple

# The call's own wall and CPU time (scenario loaded and run, as the CLI
# does in its process) on stdout, beside the process's as timed outside.
PY_OUT = """
import json, sys, time
import drillsim as ds
w, c = time.perf_counter(), time.process_time()
sc = ds.Scenario.load(sys.argv[2]) if sys.argv[2] else ds.Scenario.default()
ds.run(sc, out=sys.argv[1])
print(json.dumps([time.perf_counter() - w, time.process_time() - c]))
"""

PY_MEM = """
import json, sys, time
import drillsim as ds
w, c = time.perf_counter(), time.process_time()
sc = ds.Scenario.load(sys.argv[2]) if sys.argv[2] else ds.Scenario.default()
r = ds.run(sc)
print(json.dumps([time.perf_counter() - w, time.process_time() - c]))
assert r.status == "completed" and len(r) > 0
"""


def timed(cmd: List[str], cwd: Path) -> Tuple[float, float, str]:
    """The child's wall time and CPU time [s], and its stdout."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        sys.exit(f"{cmd[:3]} failed ({done.returncode}): {done.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, done.stdout


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenario", nargs="?", default="", help="a scenario file (default: the embedded default)")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--cli", default=os.environ.get("DRILLSIM_BIN") or shutil.which("drillsim"))
    args = ap.parse_args()
    if not args.cli:
        sys.exit("no CLI: give --cli or set DRILLSIM_BIN")
    scenario = str(Path(args.scenario).resolve()) if args.scenario else ""
    work = Path(tempfile.mkdtemp(prefix="drillsim-bench-"))
    try:
        def commands(i: int) -> Dict[str, List[str]]:
            cli = [args.cli, "--quiet", "run"] + ([scenario] if scenario else [])
            return {
                "cli": cli + ["--out", str(work / f"cli-{i}")],
                "py-out": [sys.executable, "-c", PY_OUT, str(work / f"py-{i}"), scenario],
                "py": [sys.executable, "-c", PY_MEM, "", scenario],
            }

        names = list(commands(0))
        wall: Dict[str, List[float]] = {n: [] for n in names}
        cpu: Dict[str, List[float]] = {n: [] for n in names}
        # The Python calls alone, timed inside the child.
        calls = [f"{n} (call)" for n in names if n != "cli"]
        wall.update({n: [] for n in calls})
        cpu.update({n: [] for n in calls})
        for i in range(args.repeats):
            cmds = commands(i)
            order = names[i % len(names):] + names[: i % len(names)]
            for n in order:
                w, c, out = timed(cmds[n], work)
                wall[n].append(w)
                cpu[n].append(c)
                line = f"repeat {i + 1}/{args.repeats} {n:6}: wall {w:7.3f} s, cpu {c:7.3f} s"
                if n != "cli":
                    cw, cc = json.loads(out)
                    wall[f"{n} (call)"].append(cw)
                    cpu[f"{n} (call)"].append(cc)
                    line += f" (the call: wall {cw:7.3f} s, cpu {cc:7.3f} s)"
                print(line, flush=True)
        same: Optional[bool] = None
        if args.repeats:
            a = (work / "cli-0" / "samples.csv").read_bytes()
            same = a == (work / "py-0" / "samples.csv").read_bytes()
        print()
        print(f"{'':14}{'wall median':>14}{'cpu median':>14}{'wall vs cli':>14}{'cpu vs cli':>14}")
        base_w, base_c = statistics.median(wall["cli"]), statistics.median(cpu["cli"])
        for n in names + calls:
            w, c = statistics.median(wall[n]), statistics.median(cpu[n])
            print(f"{n:14}{w:12.3f} s{c:12.3f} s{100 * (w / base_w - 1):+13.1f}%{100 * (c / base_c - 1):+13.1f}%")
        print(f"\n{args.repeats} repeats; samples.csv of cli and py-out identical: {same}")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
