"""Sweep and map data at scale: Parquet, xarray, a Dask scheduler from the command line and
the workers' version check. Expected values: the sweep's own columns (a file must hold what
the result holds), and the map's own arrays indexed by their axes."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import sailform
from sailform.cli import main
from sailform.sweeps import check_worker_versions


@pytest.fixture(scope="module")
def small() -> sailform.SweepResult:
    base = sailform.paper_scenario().to_dict()
    base["simulation"]["duration_periods"] = 1
    return sailform.sweep(
        grid={"dinc_deg": [0.05, 0.1, 0.15]},
        base=base,
        strategies=["no_sail"],
        progress=False,
    )


def test_to_parquet_round_trip(small: sailform.SweepResult, tmp_path: Path) -> None:
    pq = pytest.importorskip("pyarrow.parquet")
    path = small.to_parquet(tmp_path / "sweep.parquet")
    table = pq.read_table(path)
    assert table.column_names == [*small.columns, "error"]
    for name, col in small.columns.items():
        got = table.column(name).to_numpy()
        np.testing.assert_array_equal(got, col)
        field = table.schema.field(name)
        assert field.metadata[b"unit"].decode() == sailform.sweeps.column_unit(name)
    assert table.column("error").to_pylist() == small.errors
    assert table.schema.metadata[b"sailform_version"].decode() == sailform.__version__


def test_to_xarray_has_the_four_axes() -> None:
    xr = pytest.importorskip("xarray")
    m = sailform.required_area_map(
        radii=[7.0e6, 7.4e6], dincs=[math.radians(0.1)], days=[80.0, 172.0], reflectivities=(0.0,)
    )
    ds = m.to_xarray()
    assert isinstance(ds, xr.Dataset)
    assert dict(ds.sizes) == {"day": 2, "radius": 2, "dinc": 1, "reflectivity": 1}
    np.testing.assert_array_equal(ds["radius"].values, m.radii)
    a = ds["area_to_mass"]
    assert a.dims == ("day", "radius", "dinc", "reflectivity")
    assert a.attrs["units"] == m.units["area_to_mass"]
    np.testing.assert_array_equal(a.sel(day=172.0, radius=7.4e6).values, m["area_to_mass"][1, 1])
    assert ds.attrs["year"] == m.year


def _local_cluster() -> Any:
    distributed = pytest.importorskip("distributed")
    return distributed.LocalCluster(
        n_workers=1,
        processes=False,
        threads_per_worker=1,
        dashboard_address=None,
        silence_logs=40,
    )


def test_worker_version_check() -> None:
    distributed = pytest.importorskip("distributed")
    with _local_cluster() as cluster, distributed.Client(cluster) as client:
        versions = check_worker_versions(client)
        assert set(versions.values()) == {sailform.__version__}
        with pytest.raises(RuntimeError, match="0.0.0-other"):
            check_worker_versions(client, expected="0.0.0-other")


def test_sweep_cli_on_a_scheduler(
    small: sailform.SweepResult, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    root = Path(__file__).resolve().parents[1]
    grid = tmp_path / "grid.toml"
    grid.write_text(
        f'base = "{root / "scenarios" / "paper-2009.toml"}"\n'
        'strategies = ["no_sail"]\n'
        "[set]\nsimulation.duration_periods = 1\n"
        "[axes]\ndinc_deg = [0.05, 0.1, 0.15]\n",
        encoding="utf-8",
    )
    out = tmp_path / "rows.csv"
    with _local_cluster() as cluster:
        code = main(
            ["sweep", str(grid), "--out", str(out), "--scheduler", cluster.scheduler_address]
            + ["--quiet"]
        )
    assert code == 0, capsys.readouterr().err
    lines = out.read_text(encoding="utf-8").splitlines()
    assert len(lines) == 1 + len(small)
    # Unreachable scheduler: one line, exit 2.
    code = main(
        ["sweep", str(grid), "--out", str(out), "--scheduler", "tcp://127.0.0.1:9"]
        + ["--scheduler-timeout", "1", "--quiet"]
    )
    assert code == 2
    assert "--scheduler" in capsys.readouterr().err
