"""occupant from Python: the 3-D vehicle-occupant crash model's runtime.

Everything here calls the same Rust library as the ``occupant`` command line, in
memory (no files are written), with the GIL released during runs, so the numbers are
the command line's bit for bit:

* :class:`Scenario` -- a scenario from a file, TOML text or a dict, with parameters
  overridden by dotted key (``"laws.muscle_levels.nt"``, ``"occupant.joints.nt.stop.k1"``);
* :meth:`Scenario.simulate` -> :class:`Simulation` -- ``occupant simulate``: the
  history as NumPy arrays (the values of ``history.csv``) with units, the summary, and
  pandas / Arrow tables with the units in the column metadata;
* :func:`evaluate` -- ``occupant eval``: G, f and the measures at one state;
* :func:`derive` -- ``occupant derive ...``: the Chapter-8 and Appendix-E derivations;
* :func:`plan`, :func:`run_case`, :func:`sweep_table` -- a study's cases, one case's
  row, the table (``sweep.csv`` / ``sweep.parquet``); :mod:`occupant.dask` spreads a
  study over a ``dask.distributed`` cluster with them.

Bad input raises :class:`OccupantError` naming the file, key and reason.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from . import _occupant
from ._occupant import OccupantError

__all__ = [
    "OccupantError",
    "SimulationFailed",
    "Scenario",
    "Simulation",
    "StudyPlan",
    "SweepTable",
    "evaluate",
    "derive",
    "plan",
    "run_case",
    "sweep_table",
]

__version__ = _occupant.__version__


class SimulationFailed(OccupantError):
    """A run that started and failed (a numerical failure, an interruption).

    ``simulation`` holds what it computed: the history up to the failure and the
    summary with ``status = "failed"`` and the error, as ``occupant simulate`` keeps
    them on disk.
    """

    def __init__(self, message: str, simulation: "Simulation") -> None:
        super().__init__(message)
        self.simulation = simulation


@dataclass(frozen=True)
class Scenario:
    """A scenario, loaded and validated (as ``occupant simulate`` loads its file).

    Build one with :meth:`from_file`, :meth:`from_toml` or :meth:`from_dict`; vary it
    with :meth:`with_overrides`. ``text`` is the scenario's TOML, ``base_dir`` the
    folder its relative paths (occupant file, CSV tables) start from, ``name`` the
    name its errors carry, ``occupant`` the text of the occupant file
    ``occupant.toml`` the overrides of ``occupant.`` keys made (None otherwise).
    """

    text: str
    base_dir: str = "."
    name: str = "<scenario>"
    occupant: str | None = None
    notes: tuple[str, ...] = field(default=(), compare=False)
    #: The text and overrides this scenario was derived from (for further overrides).
    _base: tuple[str, dict[str, Any]] | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        notes = _occupant.check_scenario(self.text, self.name, self.base_dir, self.occupant)
        object.__setattr__(self, "notes", tuple(notes))

    @classmethod
    def from_file(cls, path: str | os.PathLike[str]) -> "Scenario":
        """The scenario file at ``path`` (relative paths in it from its folder)."""
        p = Path(path)
        try:
            text = p.read_text()
        except OSError as e:
            raise OccupantError(f"{p}: cannot read: {e.strerror}") from None
        return cls(text, base_dir=str(p.parent), name=str(p))

    @classmethod
    def from_toml(
        cls, text: str, base_dir: str | os.PathLike[str] = ".", name: str = "<toml>"
    ) -> "Scenario":
        """Scenario TOML text; relative paths in it from ``base_dir``."""
        return cls(text, base_dir=str(base_dir), name=name)

    @classmethod
    def from_dict(
        cls,
        d: Mapping[str, Any],
        base_dir: str | os.PathLike[str] = ".",
        name: str = "<dict>",
    ) -> "Scenario":
        """A scenario given as a dict of the file's keys (nested dicts for tables,
        quantities as strings with units: ``{"t_end": "150 ms", "occupant":
        "chapter8", "laws": {"stops": True}}``); relative paths from ``base_dir``."""
        text = _occupant.toml_of_json(json.dumps(d, allow_nan=False))
        return cls(text, base_dir=str(base_dir), name=name)

    def with_overrides(self, overrides: Mapping[str, Any]) -> "Scenario":
        """This scenario with the dotted keys of ``overrides`` set, as ``occupant
        sweep`` sets a case's values: scenario keys in place (``"t_end"``,
        ``"laws.muscle_levels.nt"``), ``occupant.<path>`` keys in an occupant that
        extends this scenario's occupant (``"occupant.joints.nt.stop.k1": "x 0.5"``,
        ``"occupant.torso[2].mass": "x 2"``). Overrides accumulate."""
        base_text, earlier = self._base or (self.text, {})
        merged = {**earlier, **dict(overrides)}
        text, occupant = _occupant.with_overrides(
            base_text,
            self.base_dir,
            json.dumps(merged, allow_nan=False),
            f"{self.name} with overrides",
        )
        return Scenario(
            text,
            base_dir=self.base_dir,
            name=self.name,
            occupant=occupant,
            _base=(base_text, merged),
        )

    def simulate(self, *, force: bool = False, check: bool = True) -> "Simulation":
        """Run the scenario as ``occupant simulate`` does, in memory.

        ``force`` runs what the runaway guard refuses. A run that fails after it
        started raises :class:`SimulationFailed` (carrying the partial result) unless
        ``check`` is false, when the result's ``error`` says why.
        """
        columns, summary, error = _occupant.simulate(
            self.text, self.name, self.base_dir, self.occupant, force
        )
        sim = Simulation(
            columns={n: np.frombuffer(b, dtype="<f8").copy() for n, _, b in columns},
            units={n: u for n, u, _ in columns},
            summary=json.loads(summary),
            error=error,
        )
        if error is not None and check:
            raise SimulationFailed(error, sim)
        return sim


@dataclass(frozen=True)
class Simulation:
    """A run's results: ``columns`` maps each history column's name (no unit) to its
    values (float64, the numbers ``history.csv`` holds, in its units), ``units`` each
    column's unit, ``summary`` what ``summary.json`` holds, ``error`` why a failed run
    stopped (None when it completed)."""

    columns: dict[str, np.ndarray]
    units: dict[str, str]
    summary: dict[str, Any]
    error: str | None = None

    @property
    def status(self) -> str:
        """``completed``, ``failed`` or ``interrupted``."""
        return str(self.summary.get("status"))

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def to_pandas(self) -> "pandas.DataFrame":  # noqa: F821
        """The history as a DataFrame; ``df.attrs["units"]`` maps columns to units."""
        import pandas as pd

        df = pd.DataFrame(self.columns, copy=False)
        df.attrs["units"] = dict(self.units)
        return df

    def to_arrow(self) -> "pyarrow.Table":  # noqa: F821
        """The history as an Arrow table; each field's metadata has ``unit``."""
        import pyarrow as pa

        fields = [pa.field(n, pa.float64(), metadata={"unit": self.units[n]}) for n in self.columns]
        return pa.Table.from_arrays([pa.array(v) for v in self.columns.values()], schema=pa.schema(fields))


def evaluate(
    torso: int,
    q: Sequence[float],
    qdot: Sequence[float],
    *,
    q0: Sequence[float] | None = None,
    F: Sequence[float] | None = None,
    forces: str = "free",
    measures: bool = False,
    occupant: str | os.PathLike[str] | None = None,
) -> dict[str, Any]:
    """``occupant eval``: G (as a NumPy matrix), f (an array) and, with ``measures``,
    the deformation measures at the state ``q``, ``qdot`` (SI, radians, roadmap
    order; ``q0`` the elastic reference, ``F`` the muscle forces). ``forces`` is
    ``"free"`` (inertia and gravity) or ``"all"`` (with every law). ``occupant``: an
    occupant file (needed for ``torso != 3``; default the chapter8 preset)."""
    state: dict[str, Any] = {"q": list(map(float, q)), "qdot": list(map(float, qdot))}
    if q0 is not None:
        state["q0"] = list(map(float, q0))
    if F is not None:
        state["F"] = list(map(float, F))
    out = json.loads(
        _occupant.evaluate(
            torso,
            json.dumps(state, allow_nan=False),
            forces,
            measures,
            None if occupant is None else os.fspath(occupant),
        )
    )
    out["G"] = np.array(out["G"], dtype=np.float64)
    out["f"] = np.array(out["f"], dtype=np.float64)
    return out


def _option(name: str, value: Any) -> list[str]:
    flag = "--" + name.replace("_", "-")
    if value is True:
        return [flag]
    if value is False or value is None:
        return []
    if isinstance(value, (list, tuple)):
        value = ",".join(str(v) for v in value)
    return [flag, str(value)]


def derive(command: str, *args: str, json_output: bool = True, **options: Any) -> Any:
    """``occupant derive COMMAND``: ``derive("body", weight="90.4 lbf")``,
    ``derive("torso-stops", front="105 deg", lengths=["5 in", "6 in", "7 in"])``.
    Keyword options are the command's (``head_mass`` for ``--head-mass``; lists are
    comma-joined; ``True`` for a flag); ``args`` are passed as they are. Returns the
    parsed ``--json`` output (every quantity in the seed's unit and in SI), or the
    text with ``json_output=False``."""
    argv = [command, *args]
    for k, v in options.items():
        argv += _option(k, v)
    if json_output:
        argv.append("--json")
    out = _occupant.derive(argv)
    return json.loads(out) if json_output else out


@dataclass(frozen=True)
class StudyPlan:
    """A study expanded into its cases (``occupant sweep``'s cases, none run):
    ``cases`` are opaque JSON texts for :func:`run_case`, ``peaks`` the study's
    requested peaks, ``study`` its path."""

    study: str
    cases: tuple[str, ...]
    peaks: tuple[str, ...]


def plan(study: str | os.PathLike[str]) -> StudyPlan:
    """Read a study file and expand its design into cases (as ``occupant sweep``)."""
    cases, peaks = _occupant.plan(os.fspath(study))
    return StudyPlan(os.fspath(study), tuple(cases), tuple(peaks))


def run_case(case: str, peaks: Sequence[str], out: str | os.PathLike[str] = ".") -> str:
    """Run one case of :func:`plan` (GIL released) as ``occupant sweep`` runs it in
    ``out/cases/case_NNNN`` (``out`` only names it in error messages; nothing is
    written): its row, JSON text, equal to that sweep's row bit for bit."""
    return _occupant.run_case(case, list(peaks), os.fspath(out))


@dataclass(frozen=True)
class SweepTable:
    """A study's table: ``rows`` (dicts, case order), ``csv`` (``sweep.csv``'s text)
    and ``parquet`` (``sweep.parquet``'s bytes)."""

    rows: tuple[dict[str, Any], ...]
    csv: str
    parquet: bytes

    def write(self, out: str | os.PathLike[str]) -> None:
        """Write ``out/sweep.csv`` and ``out/sweep.parquet``."""
        d = Path(out)
        d.mkdir(parents=True, exist_ok=True)
        (d / "sweep.csv").write_text(self.csv)
        (d / "sweep.parquet").write_bytes(self.parquet)

    def to_pandas(self) -> "pandas.DataFrame":  # noqa: F821
        """The table read from its Parquet bytes; ``df.attrs["units"]``: the units."""
        import io

        import pandas as pd
        import pyarrow.parquet as pq

        t = pq.read_table(io.BytesIO(self.parquet))
        df = t.to_pandas()
        df.attrs["units"] = json.loads(t.schema.metadata[b"occupant.units"])
        return df


def sweep_table(rows: Sequence[str]) -> SweepTable:
    """The rows of :func:`run_case` (JSON texts, in case order) as the table."""
    rows = list(rows)
    return SweepTable(
        tuple(json.loads(r) for r in rows),
        _occupant.table_csv(rows),
        _occupant.table_parquet(rows),
    )
