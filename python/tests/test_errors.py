"""Errors are Python exceptions carrying the command line's diagnostics."""

from __future__ import annotations

import pytest

import monorail
from conftest import run_cli


def test_a_bad_spec_raises_spec_error_with_the_cli_diagnostic(cli, paper_toml, tmp_path):
    assert 'mass = "M"' in paper_toml
    bad = tmp_path / "bad.toml"
    bad.write_text(paper_toml.replace('mass = "M"', 'mass = "M_undeclared"'), encoding="utf-8")
    with pytest.raises(monorail.SpecError) as caught:
        monorail.Vehicle(str(bad))
    e = caught.value
    assert isinstance(e, monorail.MonorailError)
    line = paper_toml[: paper_toml.index('mass = "M"')].count("\n") + 1
    assert e.file == str(bad) and e.line == line and e.column is not None
    assert f"{bad}:{line}:{e.column}:" in str(e)
    assert "M_undeclared" in str(e)
    # The very text the command line prints.
    out = run_cli(cli, "linear", str(bad), "--speed", "20")
    assert out.returncode != 0
    assert str(e) == out.stderr.rstrip()


def test_an_unknown_spec_and_a_bad_override_are_spec_errors():
    with pytest.raises(monorail.SpecError, match="not an embedded spec"):
        monorail.Vehicle("no-such-vehicle")
    with pytest.raises(monorail.SpecError, match="`y` is a coordinate, not a parameter"):
        monorail.Vehicle("paper", set={"y": 1.0})


def test_a_refused_set_changes_nothing():
    v = monorail.Vehicle("paper")
    before = v.parameters
    with pytest.raises(monorail.SpecError, match="mass"):
        v.set(M=-5.0)
    with pytest.raises(monorail.SpecError, match="not a parameter"):
        v.set(q1=1.0)
    assert v.parameters == before and v.overrides == {}


def test_bad_arguments_are_usage_errors_with_help():
    v = monorail.Vehicle("paper")
    with pytest.raises(monorail.UsageError, match="non-zero finite") as caught:
        v.linear(0.0)
    assert caught.value.help
    with pytest.raises(monorail.UsageError, match="there is no model 7"):
        v.simulate(7)
    with pytest.raises(monorail.UsageError, match="--t-end must be a positive time"):
        v.simulate(4, t_end=-1.0)
    with pytest.raises(monorail.UsageError, match="unknown input"):
        v.simulate(4, "sideways")
    with pytest.raises(monorail.UsageError, match="unknown integration method `rk4`"):
        v.simulate(4, t_end=0.2, method="rk4")


def test_a_divergent_run_is_a_simulation_error():
    # A negative guide-tyre stiffness: equilibrium holds, the sway diverges.
    v = monorail.Vehicle("paper")
    try:
        v.set(kq=-2e6)
    except monorail.SpecError:
        pytest.skip("this parameter set is refused before any run")
    with pytest.raises(monorail.SimulationError, match="simulation failed"):
        v.simulate(1, t_end=20.0)
