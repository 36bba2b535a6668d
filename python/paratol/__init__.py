"""paratol: tolerance analysis of parallel robots, from Python.

Load a robot from its tolerance file (and URDF), then run what ``paratol`` runs on
the command line::

    import paratol
    robot = paratol.Robot.load("tolerances/irsbot2.yaml")
    report = robot.check()                       # dict: check --json's report
    row = robot.analyse_pose("x=-100mm,z=-500mm")  # pandas.Series: the pose's results.csv row
    sweep = robot.sweep()                        # pandas.DataFrame: results.csv
    sweep.attrs["summary"]                       # summary.json as a dict

Tables are the ones the command line writes (the library's own writer), read with
pandas: columns, units in the names, and values are those of results.csv.
Errors are Python exceptions (``InputError``, ``AssemblyError``, ``OutputError``, all
``ParatolError``) whose text is the library's message, ``file:line:column: …`` for a
tolerance file, with ``file``, ``line`` and ``column`` attributes.
The long calls (sweep, population, batch) release the GIL: other Python threads run
meanwhile.
"""

from __future__ import annotations

import io
import json
import os
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np
import pandas as pd

from . import _native
from ._native import AssemblyError, InputError, OutputError, ParatolError

__all__ = [
    "Robot",
    "Population",
    "batch",
    "read_table",
    "ParatolError",
    "InputError",
    "AssemblyError",
    "OutputError",
    "__version__",
]

__version__: str = _native.__version__

PathLike = Union[str, "os.PathLike[str]"]

# pandas 3 reads every float exactly by default (and deprecates `float_precision`);
# before it, the round-trip parser is the exact one.
_EXACT_FLOATS = int(pd.__version__.split(".")[0]) >= 3


def read_table(text_or_path: Union[str, "os.PathLike[str]", io.StringIO]) -> pd.DataFrame:
    """A paratol CSV table (results.csv, population.csv, batch.csv, …) as a DataFrame.

    Numbers are read back exactly (the files hold each number's shortest round-trip
    text); an empty cell is NaN. ``read_table("out/irsbot2/results.csv")`` equals the
    DataFrame :meth:`Robot.sweep` returns for the same run, value for value.
    """
    if _EXACT_FLOATS:
        return pd.read_csv(text_or_path)
    return pd.read_csv(text_or_path, float_precision="round_trip")


def _table(text: str) -> pd.DataFrame:
    return read_table(io.StringIO(text))


class Population:
    """A population of robots drawn from the geometric-error bounds (``analyze --draws``).

    ``poses``: population.csv (per pose: fractions that assemble, quantiles of t* and
    E*, each with its 95 % interval); ``summary``: summary.json (the yield and the
    requirements); ``yield_curve``: yield_curve.csv, or None when the bounds do not
    scale together.
    """

    def __init__(self, poses: pd.DataFrame, summary: Dict[str, Any],
                 yield_curve: Optional[pd.DataFrame]) -> None:
        self.poses = poses
        self.summary = summary
        self.yield_curve = yield_curve

    def __repr__(self) -> str:
        return (f"Population(draws={self.summary.get('draws')}, "
                f"poses={len(self.poses)}, yield={self.summary.get('yield')})")


class Robot:
    """A robot: the tolerance file's model with its leg graph and variable layout."""

    def __init__(self, native: "_native.Robot") -> None:
        self._native = native

    @classmethod
    def load(cls, tolerances: PathLike, urdf: Optional[PathLike] = None) -> "Robot":
        """Load a tolerance file and its robot (``urdf`` overrides the file's ``robot:``)."""
        return cls(_native.Robot.load(os.fspath(tolerances),
                                      None if urdf is None else os.fspath(urdf)))

    @classmethod
    def from_strings(cls, tolerances: str, urdf: str, tolerances_name: str = "robot.yaml",
                     urdf_name: str = "robot.urdf") -> "Robot":
        """Load from the texts of a tolerance file and a URDF (no ``extends:``); the
        names are the ones error messages give."""
        return cls(_native.Robot.from_strings(tolerances, urdf, tolerances_name, urdf_name))

    @property
    def name(self) -> str:
        """The robot's name in its URDF."""
        return self._native.name

    @property
    def axes(self) -> List[str]:
        """The workspace grid's axes (platform coordinates or actuated joints)."""
        return list(self._native.axes)

    @property
    def columns(self) -> List[str]:
        """results.csv's coordinate columns (names with units), grid order."""
        return list(self._native.columns)

    def grid(self) -> np.ndarray:
        """The workspace grid: an array of shape (poses, axes), SI (m, rad), in
        results.csv's row order."""
        poses = self._native.grid()
        return np.asarray(poses, dtype=float).reshape(len(poses), len(self.axes))

    def check(self) -> Dict[str, Any]:
        """``paratol check --json``'s report: structure, assembled initial pose, mobility,
        ``failures`` and ``warnings``. Raises AssemblyError when the initial pose does
        not assemble."""
        return json.loads(self._native.check_json())

    def analyse_pose(self, at: Union[str, Sequence[float], Dict[str, float]],
                     sources: str = "all") -> pd.Series:
        """Every figure at one pose: its results.csv row (as ``analyze --at`` writes it).

        ``at``: ``"x=-100mm,z=-500mm"`` (units required), or the coordinates SI in
        :attr:`axes` order, or a dict axis -> SI value. ``sources``: ``"all"`` or
        ``"clearances"``.
        """
        if isinstance(at, dict):
            missing = [a for a in self.axes if a not in at]
            unknown = [k for k in at if k not in self.axes]
            if missing or unknown:
                raise InputError(f"at: expected the axes {', '.join(self.axes)}; "
                                 f"missing {missing}, unknown {unknown}")
            at = [float(at[a]) for a in self.axes]
        elif not isinstance(at, str):
            at = [float(v) for v in at]
        return _table(self._native.analyse_pose_csv(at, sources)).iloc[0]

    def sweep(self, sources: str = "all", threads: Optional[int] = None) -> pd.DataFrame:
        """The three analyses over the workspace grid: results.csv as a DataFrame (one
        row per grid pose), summary.json as ``.attrs["summary"]``. ``sources``:
        ``"all"`` or ``"clearances"``; ``threads``: workers (default every core). The
        GIL is released while it runs."""
        csv, summary = self._native.sweep_csv(sources, threads)
        frame = _table(csv)
        frame.attrs["summary"] = json.loads(summary)
        return frame

    def population(self, draws: Optional[int] = None, seed: Optional[int] = None,
                   error_draws: Optional[int] = None,
                   threads: Optional[int] = None) -> Population:
        """Statistics over ``draws`` robots drawn from the geometric-error bounds (default:
        the file's ``geometric_errors: draws``), ``seed`` overriding the file's; the first
        ``error_draws`` also get certified error bounds. The GIL is released."""
        poses, summary, curve = self._native.population_csv(draws, seed, error_draws, threads)
        return Population(_table(poses), json.loads(summary),
                          None if curve is None else _table(curve))

    def __repr__(self) -> str:
        return repr(self._native)


def batch(designs: Sequence[PathLike], out: PathLike, variants: Optional[PathLike] = None,
          sources: str = "all", threads: Optional[int] = None, shard: Optional[str] = None,
          resume: bool = False) -> pd.DataFrame:
    """``paratol batch``: every design checked against its requirements into the folder
    ``out`` (replaced whole), batch.csv returned as a DataFrame and batch.json as
    ``.attrs["report"]``. A design with bad input is a row with status ``input_error``
    and its message. ``shard``: ``"K/N"``. The GIL is released while it runs (the
    pictures are not drawn: the module is built without them)."""
    args = {
        "variants": None if variants is None else os.fspath(variants),
        "sources": sources,
        "threads": threads,
        "shard": shard,
        "resume": resume,
    }
    csv, report = _native.batch_csv([os.fspath(d) for d in designs], os.fspath(out), args)
    frame = _table(csv)
    frame.attrs["report"] = json.loads(report)
    return frame
