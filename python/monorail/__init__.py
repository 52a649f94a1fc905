"""monorail: equations of motion of rubber-tyred guided vehicles from a
declarative spec, with the command line's analyses as Python calls.

    import monorail
    v = monorail.Vehicle("paper")            # an embedded spec, or a path to a .toml
    v.set(M=15000)                           # like --set M=15000
    lin = v.linear(20.0)                     # lin.M, lin.K, lin.A (numpy), lin.modes
    sim = v.simulate(4, "lateral-step", speed=20.0, t_end=2.0)
    sim.time, sim.coordinate("y"), sim.tyres["q1"]["radial_force"]

Every number is the command line's (the same library computes it); errors
are :class:`SpecError`, :class:`UsageError`, :class:`SimulationError`, all
:class:`MonorailError`, whose message is the command line's diagnostic.
The work of every call runs with the interpreter lock released.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from . import _monorail
from ._monorail import (
    MonorailError,
    SimulationError,
    SpecError,
    UsageError,
    embedded_specs,
    read_plan,
)

__version__: str = _monorail.__version__

__all__ = [
    "Vehicle",
    "Linear",
    "Locus",
    "Simulation",
    "MonorailError",
    "SpecError",
    "UsageError",
    "SimulationError",
    "embedded_specs",
    "read_plan",
]

MATRIX_NAMES = ("M", "C", "K", "Cnc", "Cbar", "K_input", "A")


@dataclass
class Linear:
    """Model 1 at one speed: the `linear --json` document, matrices as numpy arrays."""

    speed: float
    coordinates: list[dict[str, Any]]
    matrices: dict[str, np.ndarray]
    modes: list[dict[str, Any]]

    @property
    def M(self) -> np.ndarray:  # noqa: N802 (the paper's names)
        """Mass matrix."""
        return self.matrices["M"]

    @property
    def C(self) -> np.ndarray:  # noqa: N802
        """Radial damping."""
        return self.matrices["C"]

    @property
    def K(self) -> np.ndarray:  # noqa: N802
        """Stiffness."""
        return self.matrices["K"]

    @property
    def Cnc(self) -> np.ndarray:  # noqa: N802
        """Slip damping (paper eq. 8)."""
        return self.matrices["Cnc"]

    @property
    def Cbar(self) -> np.ndarray:  # noqa: N802
        """C - Cnc / |Vx|."""
        return self.matrices["Cbar"]

    @property
    def K_input(self) -> np.ndarray:  # noqa: N802
        """Input stiffness dQ/dx_r."""
        return self.matrices["K_input"]

    @property
    def A(self) -> np.ndarray:  # noqa: N802
        """State matrix of eq. (9), state (qdot, q)."""
        return self.matrices["A"]

    @property
    def eigenvalues(self) -> np.ndarray:
        """The modes' eigenvalues (Im >= 0), by frequency, as complex numbers."""
        return np.array([complex(*m["eigenvalue"]) for m in self.modes])


@dataclass
class Locus:
    """A root locus of model 1: the `locus --json` document."""

    coordinates: list[dict[str, Any]]
    speeds: np.ndarray
    tracks: list[dict[str, Any]]
    limit: list[dict[str, Any]]

    def track(self, name: str) -> dict[str, Any]:
        """The track called `name` (e.g. "lower sway")."""
        for t in self.tracks:
            if t["name"] == name:
                return t
        raise KeyError(f"no track `{name}`; the tracks are: {', '.join(t['name'] for t in self.tracks)}")


@dataclass
class Simulation:
    """One transient: samples, states, every output group, and the summaries
    of `simulate --json`."""

    model: int
    speed: float
    input: str
    time: np.ndarray
    states: np.ndarray
    state_names: list[str]
    coordinates: list[str]
    outputs: dict[str, dict[str, dict[str, np.ndarray]]]
    summary: dict[str, dict[str, float]]
    lift_off: list[dict[str, Any]]
    stats: dict[str, int]

    @property
    def tyres(self) -> dict[str, dict[str, np.ndarray]]:
        """Per tyre: `radial_force`, `lateral_force`, `cornering_stiffness` (N, N/rad)."""
        return self.outputs["tyres"]

    @property
    def elements(self) -> dict[str, dict[str, np.ndarray]]:
        """Per force-element output (`<element>`, or `<element>_<axis>` for a
        bushing): `deflection`, `rate`, `force` (m, m/s, N; rad, rad/s, N m for
        a torsion element). Empty for a vehicle without elements."""
        return self.outputs["elements"]

    def coordinate(self, name: str) -> np.ndarray:
        """The series of coordinate `name` (m or rad)."""
        return self.state(name)

    def state(self, name: str) -> np.ndarray:
        """The series of state `name` (a coordinate or its rate)."""
        try:
            return self.states[:, self.state_names.index(name)]
        except ValueError:
            raise KeyError(f"no state `{name}`; the states are: {', '.join(self.state_names)}") from None


class Vehicle:
    """A vehicle spec, derived and compiled once, at a parameter set.

    `spec` is a path to a `.toml` spec (anything containing `/` or ending in
    `.toml`) or the name of an embedded spec (:func:`embedded_specs`); `set`
    overrides parameters as `--set NAME=VALUE` does.
    """

    def __init__(self, spec: str | os.PathLike[str] = "paper", set: Mapping[str, float] | None = None):
        spec = os.fspath(spec)
        self._native = _monorail.Vehicle(spec, dict(set) if set else None)

    # A Vehicle is pickled as its spec and overrides (a worker derives it again).
    def __reduce__(self):
        return (Vehicle, (self.spec, self.overrides))

    def __repr__(self) -> str:
        return f"Vehicle({self.spec!r}, set={self.overrides!r})"

    @property
    def spec(self) -> str:
        """The spec argument it was loaded from."""
        return self._native.spec

    @property
    def name(self) -> str:
        """The spec's name."""
        return self._native.name

    @property
    def overrides(self) -> dict[str, float]:
        """The overrides applied so far, in order."""
        return self._native.overrides

    @property
    def parameters(self) -> dict[str, float]:
        """Every parameter's current value, by name."""
        return self._native.parameters

    @property
    def parameter_info(self) -> list[dict[str, Any]]:
        """The declared parameters: name, value, unit, meaning."""
        return self._native.parameter_info

    @property
    def coordinates(self) -> list[dict[str, str]]:
        """The generalised coordinates: name, motion, axis, input."""
        return self._native.coordinates

    @property
    def tyres(self) -> list[str]:
        """The tyre names, in output order."""
        return self._native.tyres

    def set(self, **values: float) -> "Vehicle":
        """Sets parameters like `--set`; refused values change nothing. Returns self."""
        self._native.set(**values)
        return self

    def linear(self, speed: float) -> Linear:
        """Model 1's matrices and modes at `speed` (m/s), as `monorail linear --json`."""
        d = self._native.linear(speed)
        return Linear(d["speed"], d["coordinates"], d["matrices"], d["modes"])

    def sensitivities(self, speed: float) -> dict[str, Any]:
        """Every mode's `d lambda / d p`, `d f / d p` and `d zeta / d p` for every
        parameter at `speed` (m/s), as `monorail linear --sensitivities --json`."""
        return self._native.sensitivities(speed)

    def linear_about(
        self, speed: float, model: int = 4, state: Mapping[str, float] | None = None
    ) -> dict[str, Any]:
        """Model `model` (2-4) linearised by its exact Jacobian about its static
        equilibrium, or about `state` (coordinates and rates `<name>dot` by
        name; an absent one is 0), as `monorail linear --about ... --json`;
        `state_matrix` is a numpy array."""
        return self._native.linear_about(speed, model, dict(state) if state is not None else None)

    def locus(self, start: float = 4.0, stop: float = 30.0, step: float = 0.5) -> Locus:
        """The root locus over speeds `start..stop` by `step` (m/s) with the eq. (13) limit."""
        d = self._native.locus(start, stop, step)
        return Locus(d["coordinates"], np.asarray(d["speeds"]), d["tracks"], d["limit"])

    def simulate(
        self,
        model: int,
        input: str | os.PathLike[str] = "lateral-step",
        speed: float = 20.0,
        t_end: float = 2.0,
        **options: Any,
    ) -> Simulation:
        """Model `model` (1-4) from rest under `input` (lateral-step,
        combined-step or a CSV profile) at `speed` for `t_end` s; `options`:
        output_step, rtol, atol, max_steps, max_samples, method ("dopri5" or
        "dop853"; the CLI's defaults)."""
        d = self._native.simulate(model, os.fspath(input), speed, t_end, **options)
        return Simulation(**d)

    def study(self, out: str | os.PathLike[str]) -> dict[str, Any]:
        """The paper's section-5 study written into `out`: {report, summary, replaced}."""
        return self._native.study(os.fspath(out))

    def generate(self, out: str | os.PathLike[str]) -> list[Path]:
        """Writes the generated Rust module into `out`; the paths written."""
        return [Path(p) for p in self._native.generate(os.fspath(out))]

    def sweep(self, plan: str | os.PathLike[str], jobs: int | None = None) -> list[dict[str, Any]]:
        """Runs a plan file (docs/sweep.md) on `jobs` threads: one dict per point, in plan order."""
        return self._native.sweep(os.fspath(plan), jobs)

    def sweep_points(
        self,
        points: list[Mapping[str, float]],
        simulate: Mapping[str, Any] | None = None,
        linear: bool = False,
        jobs: int | None = None,
        first: int = 1,
    ) -> list[dict[str, Any]]:
        """Runs `points` (dicts of parameter values) with a simulation and/or
        the linear analysis: one dict per point, numbered from `first`."""
        return self._native.sweep_points(
            [dict(p) for p in points], dict(simulate) if simulate else None, linear, jobs, first
        )
