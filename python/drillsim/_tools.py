"""The other subcommands of the CLI as calls: ``model``, ``reduce``,
``calibrate`` and ``continue_`` (``drillsim continue``)."""

from __future__ import annotations

import csv
import io
import json
import os
from typing import TYPE_CHECKING, Any, Dict, List, Optional, Union

import numpy as np
from numpy.typing import NDArray

from . import _drillsim

if TYPE_CHECKING:  # pragma: no cover
    import pandas

PathLike = Union[str, "os.PathLike[str]"]


class Table:
    """A CSV table the library wrote: its text and its columns (numbers as
    float arrays, the empty cells NaN; text columns as lists of str)."""

    def __init__(self, text: str) -> None:
        #: The CSV text, as the CLI writes it.
        self.csv: str = text
        rows = list(csv.reader(io.StringIO(text)))
        header = rows[0] if rows else []
        body = rows[1:]
        self._rows = len(body)
        #: The columns by name, in the file's order.
        self.columns: Dict[str, Union[NDArray[np.float64], List[str]]] = {
            name: _column([r[i] if i < len(r) else "" for r in body])
            for i, name in enumerate(header)
        }

    def __len__(self) -> int:
        return self._rows

    def __getitem__(self, name: str) -> Union[NDArray[np.float64], List[str]]:
        return self.columns[name]

    def numbers(self, name: str) -> NDArray[np.float64]:
        """A numeric column (TypeError for a text one)."""
        c = self.columns[name]
        if isinstance(c, list):
            raise TypeError(f"column {name!r} is text, not numbers")
        return c

    def text(self, name: str) -> List[str]:
        """A column as the file's strings."""
        c = self.columns[name]
        if isinstance(c, list):
            return c
        rows = list(csv.reader(io.StringIO(self.csv)))
        i = rows[0].index(name)
        return [r[i] for r in rows[1:]]

    def to_pandas(self) -> "pandas.DataFrame":
        """The table as ``pandas.read_csv`` reads the file (pandas must be
        installed)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the venv
            raise ImportError("Table.to_pandas() needs pandas: pip install pandas") from e
        return pd.read_csv(io.StringIO(self.csv))

    def __repr__(self) -> str:
        return f"{type(self).__name__}(rows={len(self)}, columns={list(self.columns)!r})"


def _column(values: List[str]) -> Union[NDArray[np.float64], List[str]]:
    try:
        return np.array([float(v) if v != "" else np.nan for v in values], dtype=np.float64)
    except ValueError:
        return values


def model(rig: Optional[PathLike] = None, *, provenance: bool = False) -> str:
    """``drillsim model [RIG]``: the URDF text of a rig file (TOML; the lab
    rig without one), or with ``provenance`` where each value comes from."""
    return _drillsim.model(None if rig is None else os.fspath(rig), provenance=provenance)


class Reduction:
    """``drillsim reduce``'s result: the ROM scenario's TOML text (load it
    with ``Scenario.from_text``) and the identified parameters beside beam
    theory (the table the CLI prints on stderr)."""

    def __init__(self, text: str, table: str) -> None:
        self.text: str = text
        self.table: str = table

    def __repr__(self) -> str:
        return f"Reduction(text=<{len(self.text)} chars>)"


def reduce(
    urdf: PathLike,
    *,
    model: str = "rom.exact3",
    speed_rpm: float = 73.8,
    pair: str = "rubber-aluminium",
) -> Reduction:
    """``drillsim reduce URDF``: identifies a reduced-order model of a URDF
    rig from static tests on the multibody (a few seconds)."""
    text, table = _drillsim.reduce(os.fspath(urdf), model=model, speed_rpm=speed_rpm, pair=pair)
    return Reduction(text, table)


def calibrate(
    spec: PathLike, *, out: Optional[PathLike] = None, threads: int = 0
) -> Dict[str, Any]:
    """``drillsim calibrate SPEC``: writes the calibration's folder (``out``,
    default ``out/calibrate/<name>``) and returns its result: the best chi^2
    and, per parameter, its value and interval."""
    result: Dict[str, Any] = json.loads(
        _drillsim.calibrate(
            os.fspath(spec), out=None if out is None else os.fspath(out), threads=threads
        )
    )
    return result


class Continuation:
    """``drillsim continue``'s result: ``branches`` (branches.csv),
    ``points`` (points.csv: the special points), the summary the CLI
    prints, and the folder written (with continuation.json and
    bifurcation.png)."""

    def __init__(self, branches: str, points: str, summary: str, out: str) -> None:
        self.branches: Table = Table(branches)
        self.points: Table = Table(points)
        self.summary: str = summary
        self.out: str = out

    def __repr__(self) -> str:
        return f"Continuation(points={len(self.branches)}, special={len(self.points)}, out={self.out!r})"


def continue_(
    scenario: _drillsim.Scenario,
    to: float,
    *,
    param: str = "drive.speed_rpm",
    out: Optional[PathLike] = None,
    max_points: int = 200,
    ds_max: float = 0.1,
) -> Continuation:
    """``drillsim continue``: the steady states of a speed-driven ROM
    scenario (rom.exact3, rom.liao3) continued in ``param`` from the
    scenario's value to ``to``, with stability and special points."""
    b, p, s, o = _drillsim.continue_(
        scenario,
        to,
        param=param,
        out=None if out is None else os.fspath(out),
        max_points=max_points,
        ds_max=ds_max,
    )
    return Continuation(b, p, s, o)
