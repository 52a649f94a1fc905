"""A simulation releases the interpreter lock: while two threads simulate,
a third keeps running Python, and the two runs overlap in time.

The criteria do not compare durations with a threshold of seconds (the
machine is shared): with the lock held for a whole run, the observer thread
could not take a sample during it (its largest gap would be the run's whole
length) and the two runs could not overlap at all. Released, the observer's
largest gap is a few switch intervals and the runs overlap for most of their
length. Half of a run is the dividing line between the two cases."""

from __future__ import annotations

import threading
import time

import monorail


def test_two_simulations_run_concurrently_with_python():
    v = monorail.Vehicle("paper")
    # Long enough that a run is many switch intervals (5 ms) even on a fast machine.
    kwargs = dict(model=4, input="lateral-step", speed=20.0, t_end=120.0, output_step=1e-2)
    start = time.perf_counter()
    v.simulate(**kwargs)
    single = time.perf_counter() - start
    spans: dict[int, tuple[float, float]] = {}

    def run(k: int) -> None:
        t0 = time.perf_counter()
        v.simulate(**kwargs)
        spans[k] = (t0, time.perf_counter())

    threads = [threading.Thread(target=run, args=(k,)) for k in range(2)]
    samples = []
    for t in threads:
        t.start()
    while any(t.is_alive() for t in threads):
        samples.append(time.perf_counter())
        time.sleep(0.001)
    for t in threads:
        t.join()
    (a0, a1), (b0, b1) = spans[0], spans[1]
    shorter = min(a1 - a0, b1 - b0)
    overlap = min(a1, b1) - max(a0, b0)
    assert overlap > 0.5 * shorter, f"runs {spans} overlap {overlap:.3f} s of {shorter:.3f} s"
    during = [s for s in samples if a0 <= s <= max(a1, b1)]
    gaps = [b - a for a, b in zip(during, during[1:])]
    assert gaps and max(gaps) < 0.5 * shorter, f"observer gap {max(gaps, default=0):.3f} s, run {shorter:.3f} s"
    print(f"one run {single:.3f} s; two threads {max(a1, b1) - min(a0, b0):.3f} s; largest observer gap {max(gaps):.4f} s")
