"""Peer of the implicit-integration benchmark (benches/benches/implicit.rs):
SciPy's Radau IIA (``solve_ivp(method="Radau")``, also after Hairer and
Wanner's RADAU5) on the same stiff equations as the Rust Radau IIA.

What is compared, honestly: not model 4 itself (its right-hand side exists
only in Rust) but its linearisation about rest after the 1 s lateral step,
``x' = A x + c`` over 0.9 s, with ``A`` the Jacobian of the stiff full
vehicle's model 4 (``--set ksy=1e10``) at rest and ``c`` its right-hand side
there under the stepped input. The Rust benchmark writes ``A`` and ``c`` to
``target/peer/stiff_linear.csv`` and its own Radau run's work and end state
to ``target/peer/stiff_linear_rust.csv``; both codes get the exact Jacobian
``A`` and the same tolerances (rtol 1e-8, atol 1e-10). A right-hand side
here is one numpy matrix-vector product, in Rust a plain loop: the wall
times compare the integrators' overheads on a 30-state system, not model
evaluation.

Run with ``benches/peer/run.sh radau_scipy.py`` after ``cargo bench --bench
implicit``.
"""

import os
import statistics
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
PEER = os.path.join(ROOT, "target", "peer")
RTOL, ATOL, T_END = 1e-8, 1e-10, 0.9


def load():
    path = os.path.join(PEER, "stiff_linear.csv")
    with open(path) as f:
        n = int(f.readline())
        rows = [np.array([float(v) for v in f.readline().split(",")]) for _ in range(n + 1)]
    return np.vstack(rows[:n]), rows[n]


def main():
    try:
        A, c = load()
    except OSError as e:
        sys.exit(f"{e}: run `cargo bench --bench implicit` first")
    n = len(c)
    calls = {"rhs": 0}

    def rhs(t, x):
        calls["rhs"] += 1
        return A @ x + c

    def jac(t, x):
        return A

    x0 = np.zeros(n)

    def run(rtol, atol):
        calls["rhs"] = 0
        return solve_ivp(rhs, (0.0, T_END), x0, method="Radau", rtol=rtol, atol=atol, jac=jac)

    reference = run(1e-12, 1e-14)
    half = n // 2
    print(f"SciPy {__import__('scipy').__version__} Radau, {n} states, t = 0..{T_END} s; error: coordinates at t_end against SciPy at rtol 1e-12")
    print("| code | rtol | steps | rhs | Jacobians | LUs | error at t_end | wall (median of 5) |")
    # The benchmark's tolerances, then looser ones: SciPy's error control
    # (no tolerance transformation) is stricter than RADAU5's at equal rtol,
    # so equal accuracy is reached at a looser rtol.
    for scale in (1.0, 1e1, 1e2, 1e3):
        rtol, atol = RTOL * scale, ATOL * scale
        r = run(rtol, atol)
        times = []
        for _ in range(5):
            t0 = time.perf_counter()
            run(rtol, atol)
            times.append(time.perf_counter() - t0)
        wall = statistics.median(times)
        err = np.max(np.abs(r.y[half:, -1] - reference.y[half:, -1]))
        print(f"| scipy Radau | {rtol:g} | {len(r.t) - 1} | {r.nfev} | {r.njev} | {r.nlu} | {err:.2e} | {wall * 1e3:.2f} ms |")
        if scale == 1.0:
            nfev = r.nfev
    rust_path = os.path.join(PEER, "stiff_linear_rust.csv")
    if os.path.exists(rust_path):
        with open(rust_path) as f:
            f.readline()
            steps, rejected, nrhs, njac, nlu = (int(v) for v in f.readline().split(","))
            end = np.array([float(v) for v in f.readline().split(",")])
        rerr = np.max(np.abs(end[half:] - reference.y[half:, -1]))
        print(f"| monorail radau5 | {RTOL:g} | {steps} (+{rejected} rejected) | {nrhs} | {njac} | {nlu} | {rerr:.2e} | (divan: linear_radau5) |")
        print(f"rhs ratio scipy / monorail at rtol {RTOL:g} = {nfev / nrhs:.2f}")


if __name__ == "__main__":
    main()
