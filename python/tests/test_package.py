"""The package's surface: the type stubs describe the extension module as
built, and inputs beyond the paper's steps (a CSV profile, a CSV plan) take
the command line's paths."""

from __future__ import annotations

import ast
import csv
from pathlib import Path

import numpy as np

import monorail
from conftest import cli_json, run_cli
from test_agreement import assert_close_tree


def stub_names() -> tuple[set[str], set[str]]:
    """Top-level names and `Vehicle` members declared in _monorail.pyi."""
    tree = ast.parse(Path(monorail._monorail.__file__).with_name("_monorail.pyi").read_text())
    top, members = set(), set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            top.add(node.target.id)
        if isinstance(node, ast.ClassDef) and node.name == "Vehicle":
            members = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
    return top, members


def test_the_stubs_describe_the_extension_module():
    top, members = stub_names()
    native = {n for n in dir(monorail._monorail) if not n.startswith("_")} | {"__version__"}
    assert top == native
    public = {n for n in dir(monorail._monorail.Vehicle) if not n.startswith("_")} | {"__init__"}
    assert members == public
    assert (Path(monorail.__file__).parent / "py.typed").is_file()


def test_a_csv_profile_input_is_the_clis(cli, tmp_path):
    v = monorail.Vehicle("paper")
    inputs = [c["input"] for c in v.coordinates]
    profile = tmp_path / "profile.csv"
    rows = ["t," + ",".join(inputs)]
    for k in range(11):
        t = 0.05 * k
        rows.append(f"{t}," + ",".join(f"{0.004 * np.sin(8 * t + j):.6f}" for j in range(len(inputs))))
    profile.write_text("\n".join(rows) + "\n")
    sim = v.simulate(2, profile, speed=15.0, t_end=0.5)
    js = cli_json(cli, "simulate", "paper", "--model", "2", "--input", str(profile), "--speed", "15", "--t-end", "0.5")
    for c in sim.coordinates:
        assert_close_tree(sim.coordinate(c).tolist(), js["samples"][c], c)
    assert sim.input == js["input"]


def test_a_csv_plan_gives_the_cli_table(cli, tmp_path):
    plan = tmp_path / "plan.csv"
    plan.write_text("kp,Vx\n9e5,12\n1.1e6,18\n1.3e6,24\n")
    out = run_cli(cli, "sweep", "paper", "--plan", str(plan), "--out", str(tmp_path / "t.csv"), "--linear")
    assert out.returncode == 0, out.stderr
    with open(tmp_path / "t.csv", newline="") as f:
        table = list(csv.DictReader(f))
    points = [{"kp": float(r["kp"]), "Vx": float(r["Vx"])} for r in table]
    rows = monorail.Vehicle("paper").sweep_points(points, linear=True)
    assert [r["min_damping_ratio"] for r in rows] == [float(r["min_damping_ratio"]) for r in table]
    assert [r["least_damped_mode"] for r in rows] == [r["least_damped_mode"] for r in table]
