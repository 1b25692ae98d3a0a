"""The shipped study on a dask.distributed LocalCluster with 2 workers equals
`occupant sweep`'s table: sweep.csv's text and sweep.parquet's bytes."""

import time

import pytest

import occupant
import occupant.dask
from conftest import SCENARIOS, cli

STUDY = SCENARIOS / "studies/nt_stop_and_muscle.toml"


def test_a_study_on_a_local_cluster_equals_occupant_sweep(occupant_bin, tmp_path):
    distributed = pytest.importorskip("distributed")
    out = tmp_path / "study"
    started = time.perf_counter()
    cli(occupant_bin, "sweep", STUDY, "--out", out, "--jobs", "2")
    cli_wall = time.perf_counter() - started
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        client.run(lambda: __import__("occupant"))  # workers warm
        started = time.perf_counter()
        table = occupant.dask.sweep(client, STUDY, out=out / "dask")
        wall = time.perf_counter() - started
    n = len(table.rows)
    print(f"\n{n} cases: occupant sweep --jobs 2 {n / cli_wall:.2f} runs/s (with process start), "
          f"Dask LocalCluster 2 workers {n / wall:.2f} runs/s")
    assert n == 9
    assert table.csv == (out / "sweep.csv").read_text()
    assert table.parquet == (out / "sweep.parquet").read_bytes()
    assert (out / "dask/sweep.csv").read_text() == table.csv
    df = table.to_pandas()
    assert list(df.columns) == table.csv.splitlines()[0].split(",")
    assert df.attrs["units"]["t_reached [s]"] == "s"
    assert (df["status"] == "completed").all()


def test_the_same_study_case_by_case_in_this_process(occupant_bin, tmp_path):
    """No cluster: plan, run_case, sweep_table give the same text (a failing case
    included: its reason names the case's scenario under `out`)."""
    study = tmp_path / "study.toml"
    study.write_text(
        f'scenario = "{SCENARIOS / "frontal_15mph.toml"}"\ndesign = "list"\n'
        '[[parameter]]\nkey = "integrator.min_step"\nvalues = ["1e-14 s", "5 furlongs"]\n'
    )
    out = tmp_path / "out"
    cli(occupant_bin, "sweep", study, "--out", out)
    p = occupant.plan(study)
    table = occupant.sweep_table([occupant.run_case(c, p.peaks, out) for c in p.cases])
    assert table.csv == (out / "sweep.csv").read_text()
    assert [r["status"] for r in table.rows] == ["completed", "bad input"]
