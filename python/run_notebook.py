"""Executes a notebook with nbclient in a fresh kernel of this Python (the
venv the wheel is installed in), failing on the first cell that raises;
with --extract, writes its code cells as one script instead (for mypy).

    python run_notebook.py NOTEBOOK.ipynb OUT.ipynb
    python run_notebook.py --extract NOTEBOOK.ipynb OUT.py
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
import time
from pathlib import Path

import nbformat


def extract(src: Path, out: Path) -> None:
    nb = nbformat.read(src, as_version=4)
    code = [c.source for c in nb.cells if c.cell_type == "code"]
    out.write_text("\n\n".join(code) + "\n")


KERNEL = "drillsim-ci"


def execute(src: Path, out: Path) -> None:
    from nbclient import NotebookClient

    nb = nbformat.read(src, as_version=4)
    start = time.perf_counter()
    # A kernel of this very interpreter (the venv the wheel is installed
    # in), by a kernel spec of our own found first on JUPYTER_PATH: a
    # `python3` spec elsewhere on the machine cannot shadow it.
    with tempfile.TemporaryDirectory() as jupyter:
        spec = Path(jupyter) / "kernels" / KERNEL
        spec.mkdir(parents=True)
        argv = [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"]
        (spec / "kernel.json").write_text(
            json.dumps({"argv": argv, "display_name": KERNEL, "language": "python"})
        )
        os.environ["JUPYTER_PATH"] = os.pathsep.join(
            [jupyter] + [p for p in os.environ.get("JUPYTER_PATH", "").split(os.pathsep) if p]
        )
        client = NotebookClient(
            nb,
            timeout=600,
            kernel_name=KERNEL,
            resources={"metadata": {"path": str(Path.cwd())}},
        )
        client.execute()
    nbformat.write(nb, out)
    print(f"{src}: {sum(c.cell_type == 'code' for c in nb.cells)} cells ran in {time.perf_counter() - start:.1f} s")


def main() -> None:
    args = sys.argv[1:]
    if args and args[0] == "--extract":
        extract(Path(args[1]), Path(args[2]))
    else:
        execute(Path(args[0]), Path(args[1]))


if __name__ == "__main__":
    main()
