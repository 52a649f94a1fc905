#!/bin/sh
# Runs the SciPy peer of the simulation benchmark in a venv under target/
# (created on first use). Run the Rust simulation benchmark first so that
# its converged reference (target/peer/rust_reference.csv) is compared too.
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
venv="$root/target/peer-venv"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet numpy scipy
fi
exec "$venv/bin/python" "$root/benches/peer/lateral_step.py"
