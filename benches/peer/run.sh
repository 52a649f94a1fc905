#!/bin/sh
# Runs a SciPy peer (of the simulation benchmark by default, or the script
# named by the first argument) in a venv under target/
# (created on first use). Run the Rust simulation benchmark first so that
# its converged reference (target/peer/rust_reference.csv) is compared too.
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
venv="$root/target/peer-venv"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet numpy scipy
fi
# The script to run: lateral_step.py (default) or radau_scipy.py.
exec "$venv/bin/python" "$root/benches/peer/${1:-lateral_step.py}"
