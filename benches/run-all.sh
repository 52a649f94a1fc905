#!/bin/sh
# Regenerates every number of BENCHMARKS.md in one run:
#   benches/run-all.sh            all divan benchmarks, then the SciPy peer
#   benches/run-all.sh simulation sweep   only those bench targets, then the peer
# The simulation benchmark writes its converged reference to
# target/peer/rust_reference.csv before the peer reads it; the implicit
# benchmark writes target/peer/stiff_linear.csv for benches/peer/radau_scipy.py. Compile times
# (not a divan benchmark) are measured separately by benches/compile-time.sh.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
echo "load at start: $(uptime)"
if [ $# -eq 0 ]; then
    cargo bench -p benchmarks
else
    for b in "$@"; do
        cargo bench -p benchmarks --bench "$b"
    done
fi
benches/peer/run.sh
# The implicit benchmark's peer, once its system has been exported.
if [ -f target/peer/stiff_linear.csv ]; then
    benches/peer/run.sh radau_scipy.py
fi
echo "load at end: $(uptime)"
