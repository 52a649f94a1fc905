"""Peer of the simulation benchmark: the paper's 2 s lateral step of model 4
integrated by SciPy's DOP853 (``scipy.integrate.solve_ivp``), with the model
written by hand in numpy from MODEL.md (sections 2-5, parameters of section
8), independently of the generator.

Prints the accuracy-versus-work table: for each tolerance, the largest error
of the coordinates (y, z, theta) over the 1 ms output grid against a converged
reference (DOP853 at rtol 1e-13), the right-hand-side evaluations and the
median wall time of a few runs. If the Rust benchmark wrote its own
reference (``target/peer/rust_reference.csv``), the two references are
compared too: they must agree to the reference's accuracy.

Run with ``benches/peer/run.sh`` (makes a venv under target/ with scipy).
"""

import json
import math
import os
import statistics
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

# MODEL.md section 8.
M, Ix, g = 14000.0, 25000.0, 9.81
z0, b, B, Hq, Hr = 1.2, 0.25, 0.425, 1.5, 2.4
kp, cp, kq, cq, kr, cr = 1.2e6, 5.0e3, 1.0e6, 3.0e3, 1.0e6, 3.0e3
c1p, c2p, c1q, c2q, c1r, c2r = 3.6e5, 1.17e5, 1.2e5, 3.0e4, 1.2e5, 3.0e4
kappa, Vx = 0.75, 20.0

# Preloads: running tyres carry the weight, guide and stabilising tyres by
# eq. (12): F0 = c2 tan(asin(kappa) / 2).
F0p = M * g / 2.0
F0q = c2q * math.tan(math.asin(kappa) / 2.0)
F0r = c2r * math.tan(math.asin(kappa) / 2.0)

T_STEP, AMPLITUDE, T_END = 0.1, 0.01, 2.0


def cornering(F, c1, c2):
    """Eq. (10): k_s = c1 sin(2 atan(F / c2))."""
    return c1 * math.sin(2.0 * math.atan(F / c2))


def rhs(t, X, y_r):
    """Model 4, X = (ydot, zdot, thetadot, y, z, theta); z_r = theta_r = 0."""
    ydot, zdot, thetadot, y, z, theta = X
    # Compressions (section 3) and radial forces F = F0 + k dS + c dS'.
    dS = {
        "p1": (-z + b * theta, -zdot + b * thetadot),
        "p2": (-z - b * theta, -zdot - b * thetadot),
        "q1": ((y - y_r) + Hq * theta, ydot + Hq * thetadot),
        "q2": (-(y - y_r) - Hq * theta, -ydot - Hq * thetadot),
        "r1": ((y - y_r) + Hr * theta, ydot + Hr * thetadot),
        "r2": (-(y - y_r) - Hr * theta, -ydot - Hr * thetadot),
    }
    k = {"p": kp, "q": kq, "r": kr}
    c = {"p": cp, "q": cq, "r": cr}
    F0 = {"p": F0p, "q": F0q, "r": F0r}
    F = {n: F0[n[0]] + k[n[0]] * s + c[n[0]] * sd for n, (s, sd) in dS.items()}
    # Generalised radial forces Q = -F dS/dq (dS/dq from the compressions).
    dSdq = {
        "p1": (0.0, -1.0, b),
        "p2": (0.0, -1.0, -b),
        "q1": (1.0, 0.0, Hq),
        "q2": (-1.0, 0.0, -Hq),
        "r1": (1.0, 0.0, Hr),
        "r2": (-1.0, 0.0, -Hr),
    }
    Q = [0.0, -M * g, 0.0]
    for n, d in dSdq.items():
        for i in range(3):
            Q[i] -= F[n] * d[i]
    # Slip velocities (section 4) and slip forces F_s = -k_s V_s / |Vx|.
    h = z0 + z
    wp, wm = B + y, B - y
    Vp = ydot - thetadot * (h + b * b / h)
    V = {
        "p1": Vp,
        "p2": Vp,
        "q1": zdot - thetadot * (wp + Hq * Hq / wp),
        "q2": zdot + thetadot * (wm + Hq * Hq / wm),
        "r1": zdot - thetadot * (wp + Hr * Hr / wp),
        "r2": zdot + thetadot * (wm + Hr * Hr / wm),
    }
    c1 = {"p": c1p, "q": c1q, "r": c1r}
    c2 = {"p": c2p, "q": c2q, "r": c2r}
    Fs = {n: -cornering(F[n], c1[n[0]], c2[n[0]]) * V[n] / abs(Vx) for n in F}
    # Eq. (11).
    Q[0] += Fs["p1"] + Fs["p2"]
    Q[1] += Fs["q1"] + Fs["q2"] + Fs["r1"] + Fs["r2"]
    Q[2] += (
        h * (Fs["p1"] + Fs["p2"])
        - wp * (Fs["q1"] + Fs["r1"])
        + wm * (Fs["q2"] + Fs["r2"])
    )
    return [Q[0] / M, Q[1] / M, Q[2] / Ix, ydot, zdot, thetadot]


GRID = np.linspace(0.0, T_END, 2001)


def solve(rtol, atol):
    """The lateral step from equilibrium; returns (coordinates on GRID, nfev)."""
    before = GRID[GRID <= T_STEP]
    after = GRID[GRID >= T_STEP]
    # From rest in equilibrium nothing moves before the step: the state stays
    # zero (the first segment is integrated anyway, as the Rust driver does).
    s1 = solve_ivp(
        lambda t, X: rhs(t, X, 0.0), (0.0, T_STEP), np.zeros(6),
        method="DOP853", rtol=rtol, atol=atol, t_eval=before,
    )
    s2 = solve_ivp(
        lambda t, X: rhs(t, X, AMPLITUDE), (T_STEP, T_END), s1.y[:, -1],
        method="DOP853", rtol=rtol, atol=atol, t_eval=after,
    )
    q = np.concatenate([s1.y[3:, :-1], s2.y[3:, :]], axis=1)
    return q, s1.nfev + s2.nfev


def main():
    reference, _ = solve(1e-13, 1e-15)
    rows = []
    for rtol in [1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11]:
        atol = rtol / 10.0
        q, nfev = solve(rtol, atol)
        times = []
        for _ in range(5):
            start = time.perf_counter()
            solve(rtol, atol)
            times.append(time.perf_counter() - start)
        err = float(np.max(np.abs(q - reference)))
        rows.append({"rtol": rtol, "atol": atol, "max_error": err, "rhs_calls": nfev,
                     "median_ms": 1e3 * statistics.median(times)})
        print(f"scipy DOP853 rtol {rtol:.0e}: error {err:.2e}, {nfev} rhs, "
              f"{1e3 * statistics.median(times):.1f} ms", flush=True)
    out = {"peer": "scipy DOP853", "scipy": __import__("scipy").__version__, "rows": rows}
    path = os.path.join(os.path.dirname(__file__), "..", "..", "target", "peer", "rust_reference.csv")
    if os.path.exists(path):
        rust = np.loadtxt(path, delimiter=",", skiprows=1)
        diff = float(np.max(np.abs(rust[:, 1:4].T - reference)))
        out["reference_difference"] = diff
        print(f"Rust and SciPy references differ by at most {diff:.2e}")
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    sys.exit(main())
