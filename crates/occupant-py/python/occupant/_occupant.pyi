"""Type stubs of the extension module ``occupant._occupant`` (crates/occupant-py/src/lib.rs).

Structured values cross as JSON text; history columns as little-endian float64 bytes.
The public, documented API is ``occupant`` (``__init__.py``) and ``occupant.dask``.
"""

__version__: str

class OccupantError(Exception):
    """Bad input: the message names the file or key and the reason."""

def check_scenario(text: str, name: str, base_dir: str, occupant: str | None = None) -> list[str]:
    """Load and validate scenario text; the loading notes."""

def toml_of_json(json: str) -> str:
    """TOML text of a JSON object."""

def with_overrides(base_text: str, base_dir: str, overrides: str, title: str) -> tuple[str, str | None]:
    """The scenario with the dotted keys of the JSON object ``overrides`` set; its
    text and the occupant text of ``occupant.`` keys."""

def simulate(
    text: str, name: str, base_dir: str, occupant: str | None = None, force: bool = False
) -> tuple[list[tuple[str, str, bytes]], str, str | None]:
    """``occupant simulate`` in memory: (name, unit, float64 bytes) per history
    column, the summary as JSON text, the error of a failed run."""

def evaluate(
    torso: int, state: str, forces: str = "free", measures: bool = False, occupant: str | None = None
) -> str:
    """``occupant eval`` at the state (JSON text): its JSON output."""

def derive(args: list[str]) -> str:
    """``occupant derive ARGS...``: its output."""

def plan(study: str) -> tuple[list[str], list[str]]:
    """A study's cases (JSON texts) and its peaks."""

def run_case(case: str, peaks: list[str], out: str) -> str:
    """One case's row (JSON text)."""

def table_csv(rows: list[str]) -> str:
    """``sweep.csv``'s text of the rows."""

def table_parquet(rows: list[str]) -> bytes:
    """``sweep.parquet``'s bytes of the rows."""
