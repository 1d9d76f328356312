# Stubs of the native module (python/src/lib.rs); checked by mypy --strict
# on the tests and the examples in CI. The public API is drillsim/__init__.py.
from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union, final

import numpy as np
from numpy.typing import NDArray

__version__: str
COLUMNS: List[str]

class ScenarioError(ValueError):
    """A scenario broke a rule; the message is the TOML's own."""

    file: str
    key: str
    value: str
    rule: str
    line: Optional[int]

@final
class Scenario:
    @staticmethod
    def load(path: Union[str, PathLike[str]]) -> Scenario: ...
    @staticmethod
    def from_text(text: str, name: str = "python", file: str = "<string>") -> Scenario: ...
    @staticmethod
    def default() -> Scenario: ...
    @staticmethod
    def rom_default() -> Scenario: ...
    def replace(self, values: Optional[Mapping[str, Any]] = None, /, **kwargs: Any) -> Scenario: ...
    def with_(self, values: Optional[Mapping[str, Any]] = None, /, **kwargs: Any) -> Scenario: ...
    @property
    def name(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def text(self) -> str: ...
    @property
    def model(self) -> str: ...
    @property
    def duration(self) -> float: ...
    @property
    def sample_rate(self) -> float: ...
    @property
    def hash(self) -> str: ...
    @property
    def has_sweep(self) -> bool: ...

def run(
    scenario: Scenario, *, out: Optional[str] = None, rerun: Optional[str] = None
) -> Tuple[Dict[str, NDArray[Any]], str, List[str]]: ...
def sweep(
    scenario: Scenario,
    grid: Optional[Dict[str, Any]] = None,
    *,
    threads: int = 0,
    out: Optional[str] = None,
    allow_large: bool = False,
) -> Tuple[str, str]: ...
def contact_states() -> List[str]: ...
def request_stop() -> None: ...
def model(rig: Optional[str] = None, *, provenance: bool = False) -> str: ...
def reduce(
    urdf: str, *, model: str = "rom.exact3", speed_rpm: float = 73.8, pair: str = "rubber-aluminium"
) -> Tuple[str, str]: ...
def calibrate(spec: str, *, out: Optional[str] = None, threads: int = 0) -> str: ...
def continue_(
    scenario: Scenario,
    to: float,
    *,
    param: str = "drive.speed_rpm",
    out: Optional[str] = None,
    max_points: int = 200,
    ds_max: float = 0.1,
) -> Tuple[str, str, str, str]: ...
