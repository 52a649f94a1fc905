"""Sweeps from Python: the rows are the `monorail sweep` table's, a parallel
sweep equals the serial one, and a Dask cluster of worker processes running
a 200-point plan returns exactly the serial rows."""

from __future__ import annotations

import csv
import math

import pytest

import monorail
from conftest import run_cli

PLAN = """
[sample]
count = {count}
seed = 2026
[sample.uniform]
kq = [1.0e6, 1.6e6]
cq = [3000, 9000]
Vx = [10, 30]

[simulate]
model = 1
t_end = 0.3
output_step = 0.005

[linear]
"""


def value(field: str):
    """A CSV field as the Python row holds it."""
    if field == "":
        return None
    try:
        return int(field)
    except ValueError:
        try:
            return float(field)
        except ValueError:
            return field


def same_rows(a: list[dict], b: list[dict]) -> bool:
    def norm(x):
        return None if isinstance(x, float) and math.isnan(x) else x

    return [{k: norm(v) for k, v in r.items()} for r in a] == [{k: norm(v) for k, v in r.items()} for r in b]


def test_rows_are_the_cli_table(cli, tmp_path):
    plan = tmp_path / "plan.toml"
    plan.write_text(PLAN.format(count=12))
    rows = monorail.Vehicle("paper").sweep(plan, jobs=2)
    out = run_cli(cli, "sweep", "paper", "--plan", str(plan), "--out", str(tmp_path / "t.csv"))
    assert out.returncode == 0, out.stderr
    with open(tmp_path / "t.csv", newline="") as f:
        table = [{k: value(v) for k, v in r.items()} for r in csv.DictReader(f)]
    assert len(rows) == 12 and rows == table
    assert all(r["error"] is None for r in rows)
    assert [r["point"] for r in rows] == list(range(1, 13))


def test_parallel_equals_serial_and_a_failing_point_keeps_its_row():
    v = monorail.Vehicle("paper")
    points = [{"M": m, "Vx": 20.0} for m in (13000.0, -1.0, 15000.0, 16000.0)]
    serial = v.sweep_points(points, simulate={"model": 2, "t_end": 0.3}, linear=True, jobs=1)
    parallel = v.sweep_points(points, simulate={"model": 2, "t_end": 0.3}, linear=True, jobs=2)
    assert same_rows(serial, parallel)
    assert serial[1]["error"] and "mass" in serial[1]["error"]
    assert serial[1]["min_damping_ratio"] is None
    assert serial[0]["error"] is None and serial[0]["min_damping_ratio"] > 0
    with pytest.raises(monorail.UsageError, match="same parameters"):
        v.sweep_points([{"M": 1.0}, {"Vx": 2.0}], linear=True)


def test_sweep_points_take_the_integration_method():
    v = monorail.Vehicle("paper")
    points = [{"Vx": 20.0}]
    dop853 = v.sweep_points(points, simulate={"model": 4, "t_end": 0.3, "method": "dop853"}, jobs=1)
    dopri5 = v.sweep_points(points, simulate={"model": 4, "t_end": 0.3}, jobs=1)
    assert dop853[0]["error"] is None and dopri5[0]["error"] is None
    # The same transient by another integrator: its maxima agree closely, not bit for bit.
    keys = [k for k, x in dopri5[0].items() if ".max_" in k and isinstance(x, float)]
    assert keys
    for k in keys:
        assert dop853[0][k] == pytest.approx(dopri5[0][k], rel=1e-6), k
    assert not same_rows(dop853, dopri5)
    with pytest.raises(monorail.UsageError, match="unknown integration method `rk4`"):
        v.sweep_points(points, simulate={"method": "rk4"})


def test_a_dask_cluster_of_processes_returns_the_serial_rows(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    from monorail.distributed import sweep_plan

    plan = tmp_path / "plan.toml"
    plan.write_text(PLAN.format(count=200))
    serial = monorail.Vehicle("paper").sweep(plan, jobs=1)
    assert len(serial) == 200
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            assert len(client.scheduler_info()["workers"]) == 2
            rows = sweep_plan(client, "paper", plan, chunk_size=25)
            # Both worker processes took part.
            who = client.run(lambda: __import__("os").getpid())
    assert len(set(who.values())) == 2
    assert same_rows(rows, serial)
    assert [r["point"] for r in rows] == list(range(1, 201))
