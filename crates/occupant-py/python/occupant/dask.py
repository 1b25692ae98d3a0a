"""A study on a ``dask.distributed`` cluster: the cases of ``occupant sweep`` mapped
over the cluster's workers, the rows gathered into the same table.

    from dask.distributed import Client, LocalCluster
    import occupant.dask

    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
        table = occupant.dask.sweep(client, "study.toml", out="out/study")
    table.csv        # == what `occupant sweep study.toml --out out/study` writes
    table.to_pandas()

The study is expanded here (the client) into cases whose input files travel as
text, so workers need the ``occupant`` package but not the study's files -- except
the data files a scenario reads (CSV channels, tables), whose absolute paths the
cases carry: on a real cluster put the repository (or those files) at the same path
on every worker, or on a shared file system. See docs/python.md.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

import occupant

if TYPE_CHECKING:
    from distributed import Client

__all__ = ["sweep", "run_case"]


def run_case(case: str, peaks: list[str], out: str) -> str:
    """One case on a worker: :func:`occupant.run_case` (the GIL released while it
    runs, so a worker's threads run cases in parallel)."""
    return occupant.run_case(case, peaks, out)


def sweep(
    client: "Client",
    study: str | os.PathLike[str],
    out: str | os.PathLike[str] | None = None,
    **map_options: Any,
) -> "occupant.SweepTable":
    """Run the study in ``study`` on the cluster of ``client``, one task per case
    (``client.map``), and gather the rows in case order into the table
    ``occupant sweep`` writes (:class:`occupant.SweepTable`: rows, ``csv``,
    ``parquet``). With ``out``, also write ``out/sweep.csv`` and ``out/sweep.parquet``
    (no case folders); ``out`` also names each case's scenario in error messages as
    ``occupant sweep --out out`` would, so even failed cases' rows match that table.
    ``map_options`` go to ``client.map`` (``retries``, ``resources``, ...)."""
    p = occupant.plan(study)
    where = os.fspath(out) if out is not None else "."
    n = len(p.cases)
    futures = client.map(
        run_case,
        list(p.cases),
        [list(p.peaks)] * n,
        [where] * n,
        pure=False,
        **map_options,
    )
    rows = client.gather(futures)
    table = occupant.sweep_table(rows)
    if out is not None:
        table.write(out)
    return table
