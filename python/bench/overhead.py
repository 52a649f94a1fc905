"""Timings of the Python package (issue 13), each a ratio against a baseline
measured in the same run:

- the Python call `Vehicle.simulate` (model 4, lateral step, 20 m/s, 2 s:
  the Rust run plus the conversion of every series to numpy arrays) against
  the same run timed inside Rust (`Vehicle._native._time_simulate`);
- a 64-point sweep on two threads, and on a Dask LocalCluster of two worker
  processes, against the serial sweep (wall time), and the sweep's CPU time
  on one and two threads (the work done, whatever the machine's load).

Fastest of several repeats (the machine is shared). Run after
`pip install ./python`:  python python/bench/overhead.py
"""

from __future__ import annotations

import time

import monorail

REPEATS = 30


def fastest(f, repeats=REPEATS):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    v = monorail.Vehicle("paper")
    v.simulate(4)  # warm
    # Alternated, so that both see the same load of a shared machine; wall
    # time (inside Rust and around the Python call) and this thread's CPU
    # time (around both calls: the run is on the calling thread), which a
    # loaded machine disturbs much less.
    rust = python = rust_cpu = python_cpu = float("inf")
    for _ in range(REPEATS):
        c0 = time.thread_time()
        rust = min(rust, v._native._time_simulate(1, 4, "lateral-step", 20.0, 2.0))
        c1 = time.thread_time()
        python = min(python, fastest(lambda: v.simulate(4, "lateral-step", 20.0, 2.0), 1))
        c2 = time.thread_time()
        rust_cpu, python_cpu = min(rust_cpu, c1 - c0), min(python_cpu, c2 - c1)
    print(f"simulate, wall: Rust {rust * 1e3:.3f} ms, Python call {python * 1e3:.3f} ms, ratio {python / rust:.3f}")
    print(
        f"simulate, thread CPU: Rust {rust_cpu * 1e3:.3f} ms, Python call {python_cpu * 1e3:.3f} ms, "
        f"ratio {python_cpu / rust_cpu:.3f}"
    )

    points = [{"kq": 1.0e6 + 1e4 * i, "Vx": 10.0 + (i % 8) * 2.5} for i in range(64)]
    sim = {"model": 4, "t_end": 1.0}
    serial = fastest(lambda: v.sweep_points(points, simulate=sim, linear=True, jobs=1), 3)
    threads = fastest(lambda: v.sweep_points(points, simulate=sim, linear=True, jobs=2), 3)
    print(
        f"sweep of 64 points: serial {serial:.3f} s, 2 threads {threads:.3f} s, "
        f"throughput {serial / threads:.2f}x serial"
    )
    # The work done, whatever share of the cores the machine gives: the
    # process's CPU time over every thread.
    cpu = {}
    for jobs in (1, 2):
        c0 = time.process_time()
        v.sweep_points(points, simulate=sim, linear=True, jobs=jobs)
        cpu[jobs] = time.process_time() - c0
    print(f"sweep of 64 points, process CPU time: serial {cpu[1]:.3f} s, 2 threads {cpu[2]:.3f} s")
    try:
        from dask.distributed import Client, LocalCluster

        from monorail.distributed import _vehicle, sweep
    except ImportError:
        print("dask.distributed not installed: no cluster timing")
        return
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            client.run(_vehicle, "paper", ())  # every worker derives the spec before the timing
            dask = fastest(lambda: sweep(client, "paper", points, simulate=sim, linear=True, chunk_size=8), 3)
    print(f"sweep of 64 points on a 2-process Dask cluster: {dask:.3f} s, throughput {serial / dask:.2f}x serial")


if __name__ == "__main__":
    main()
