"""drillsim from Python: drill-string dynamics of a lab rig.

A driven top disc, a flexible rod, a bottom disc with an unbalanced mass,
and the shell it bumps, rolls and sticks against; reduced-order models
(``rom.*``) and a Rapier multibody rig (``rapier``). The library is the Rust
crate ``drillsim``; this package calls it directly (no CLI, no files unless
asked for)::

    import drillsim as ds
    sc = ds.Scenario.rom_default().replace(drive__speed_rpm=70.0)
    r = ds.run(sc)
    print(r.summary["statistics"]["contact_fraction"], r.rho.max())

See docs/python.md in the drillsim repository.
"""

from __future__ import annotations

import json
import os
from typing import TYPE_CHECKING, Any, Dict, List, Mapping, Optional, Union

import numpy as np
from numpy.typing import NDArray

from . import _drillsim
from ._drillsim import COLUMNS, Scenario, ScenarioError, contact_states, request_stop
from ._tools import Continuation, Reduction, Table, calibrate, continue_, model, reduce

if TYPE_CHECKING:  # pragma: no cover
    import pandas

__all__ = [
    "COLUMNS",
    "Continuation",
    "Reduction",
    "STATES",
    "Table",
    "Run",
    "RunsTable",
    "Scenario",
    "ScenarioError",
    "__version__",
    "calibrate",
    "continue_",
    "model",
    "reduce",
    "request_stop",
    "run",
    "sweep",
]

__version__: str = _drillsim.__version__

#: The names of the contact states by code: ``STATES[run.state[i]]``.
STATES: tuple[str, ...] = tuple(contact_states())

PathLike = Union[str, "os.PathLike[str]"]


class Run:
    """The record of one run: the samples as NumPy arrays (one per column of
    ``samples.csv``, handed over from Rust without a copy), ``summary`` as
    ``summary.json`` has it, and the warnings the CLI would print."""

    t: NDArray[np.float64]
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    rho: NDArray[np.float64]
    rho_dot: NDArray[np.float64]
    whirl: NDArray[np.float64]
    whirl_rate: NDArray[np.float64]
    theta: NDArray[np.float64]
    theta_dot: NDArray[np.float64]
    phi: NDArray[np.float64]
    phi_dot: NDArray[np.float64]
    alpha: NDArray[np.float64]
    alpha_dot: NDArray[np.float64]
    psi: NDArray[np.float64]
    psi_dot: NDArray[np.float64]
    f_n: NDArray[np.float64]
    f_t: NDArray[np.float64]
    v_rel: NDArray[np.float64]
    #: Contact state codes: 0 free, 1 stick, 2 slip (:data:`STATES`).
    state: NDArray[np.uint8]
    drive_torque: NDArray[np.float64]
    energy: NDArray[np.float64]

    def __init__(
        self,
        columns: Dict[str, NDArray[Any]],
        summary: Dict[str, Any],
        warnings: List[str],
    ) -> None:
        #: The columns by name, in :data:`COLUMNS` order.
        self.columns: Dict[str, NDArray[Any]] = columns
        #: ``summary.json``'s object.
        self.summary: Dict[str, Any] = summary
        #: What the CLI would have printed as warnings (a recording's fall-back).
        self.warnings: List[str] = warnings
        for name, arr in columns.items():
            setattr(self, name, arr)

    @property
    def status(self) -> str:
        """``completed``, ``diverged`` or ``interrupted``."""
        return str(self.summary["run"]["outcome"]["status"])

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def __getitem__(self, name: str) -> NDArray[Any]:
        return self.columns[name]

    def __repr__(self) -> str:
        return (
            f"Run(scenario={self.summary['scenario']!r}, model={self.summary['model']!r}, "
            f"samples={len(self)}, status={self.status!r})"
        )

    def to_pandas(self) -> "pandas.DataFrame":
        """The samples as a DataFrame (pandas must be installed); ``state``
        as its names (a categorical), as ``samples.csv`` writes it."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the venv
            raise ImportError("Run.to_pandas() needs pandas: pip install pandas") from e
        data: Dict[str, Any] = dict(self.columns)
        data["state"] = pd.Categorical.from_codes(self.state, categories=pd.Index(STATES))
        return pd.DataFrame(data, columns=list(COLUMNS), copy=False)


def _run_of(t: Any) -> Run:
    columns, summary, warnings = t
    return Run(columns, json.loads(summary), list(warnings))


def run(
    scenario: Scenario,
    *,
    out: Optional[PathLike] = None,
    rerun: Optional[str] = None,
) -> Run:
    """Runs ``scenario`` and returns its record.

    ``out``: also write the run's folder as ``drillsim run --out`` does
    (``samples.csv``, ``summary.json``, ``frames.csv``). ``rerun``: a
    recording, in the CLI's ``--rerun`` words: ``"save"`` (``recording.rrd``
    in ``out`` or the working folder), ``"save=FILE.rrd"``, ``"spawn"``,
    ``"connect"``, ``"connect=URL"``, ``"off"``; without it the scenario's
    ``[output] rerun`` applies.

    The GIL is released while the engine runs. Ctrl-C (KeyboardInterrupt)
    stops the run as SIGINT stops ``drillsim run``: the outputs are finished
    and whole (marked interrupted), and the KeyboardInterrupt raised carries
    the record up to the stop as ``.result``.
    """
    try:
        t = _drillsim.run(
            scenario, out=None if out is None else os.fspath(out), rerun=rerun
        )
    except KeyboardInterrupt as e:
        partial = getattr(e, "partial", None)
        if partial is not None:
            e.result = _run_of(partial)  # type: ignore[attr-defined]
        raise
    return _run_of(t)


class RunsTable(Table):
    """A sweep's runs table: the columns of ``runs.csv`` (see :class:`Table`)
    and the sweep's report (points completed, diverged, failed; wall time)."""

    def __init__(self, text: str, report: Dict[str, Any]) -> None:
        super().__init__(text)
        #: The sweep's counts (``drillsim sweep``'s report).
        self.report: Dict[str, Any] = report


def sweep(
    scenario: Scenario,
    grid: Optional[Mapping[str, Any]] = None,
    *,
    threads: int = 0,
    out: Optional[PathLike] = None,
    allow_large: bool = False,
) -> RunsTable:
    """Runs a sweep over ``grid`` (the ``[sweep]`` table, as in a scenario
    file: ``{"mode": "quasi-static", "drive.speed_rpm": {"from": 40, "to":
    150, "step": 10}}``; without it the scenario's own ``[sweep]`` table) on
    ``threads`` threads (0: one a core) with the GIL released, and returns the
    runs table (``runs.csv``'s columns). ``out``: run it in a sweep folder as
    ``drillsim sweep --out`` does (resumable, with its figures). Results do
    not depend on the thread count. Ctrl-C stops it (KeyboardInterrupt)."""
    table = None if grid is None else dict(grid)
    try:
        text, report = _drillsim.sweep(
            scenario,
            table,
            threads=threads,
            out=None if out is None else os.fspath(out),
            allow_large=allow_large,
        )
    except KeyboardInterrupt as e:
        partial = getattr(e, "partial", None)
        if partial is not None:
            e.result = RunsTable(partial[0], json.loads(partial[1]))  # type: ignore[attr-defined]
        raise
    return RunsTable(text, json.loads(report))
