#!/bin/sh
# Compile time of generated code (issue 14), not run in CI:
#  1. each shipped spec's generated Rust as a crate of its own (release and
#     dev profiles, the runtime already built), one build each;
#  2. the incremental rebuild of examples/build-time after a one-line change
#     of its spec (dev profile), the change undone afterwards;
#  3. the synthetic specs of 6 to 96 tyres (benches/src/synthetic.rs) like 1.
# Usage: benches/compile-time.sh [GROUPS...] (default 1 2 4 8 16 tyre groups)
# Set SKIP_EXAMPLE=1 to leave out step 2.
# Prints one markdown table row per measurement. Scratch files live under
# target/compile-time/.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
work="$root/target/compile-time"
mkdir -p "$work/specs"
cd "$root"
groups=${*:-1 2 4 8 16}
cargo build -q --bin monorail
cargo run -q -p benchmarks --example write_synthetic -- "$work/specs" $groups
cli="$root/target/debug/monorail"

now() { date +%s.%N; }

# A crate holding one generated module; all share one target dir, so the
# runtime is compiled once (by the first, untimed, build).
crate_for() {
    spec=$1 name=$2
    dir="$work/crates/$name"
    rm -rf "$dir"
    mkdir -p "$dir/src"
    "$cli" generate "$spec" --out "$dir/src" >/dev/null
    module=$(cd "$dir/src" && ls *.rs | head -1)
    printf 'pub mod %s;\n' "${module%.rs}" >"$dir/src/lib.rs"
    cat >"$dir/Cargo.toml" <<TOML
[package]
name = "gen-$name"
version = "0.1.0"
edition = "2021"
[dependencies]
runtime = { path = "$root/runtime", package = "monorail-runtime", default-features = false }
[workspace]
TOML
    wc -l "$dir/src/$module" | awk '{print $1}'
}

# Without incremental compilation: a touched crate is compiled in full.
time_build() {
    dir=$1 profile=$2
    flag=""
    [ "$profile" = release ] && flag="--release"
    (cd "$dir" && CARGO_INCREMENTAL=0 CARGO_TARGET_DIR="$work/target" cargo build -q $flag >/dev/null 2>&1 || true)
    touch "$dir/src/lib.rs"
    start=$(now)
    (cd "$dir" && CARGO_INCREMENTAL=0 CARGO_TARGET_DIR="$work/target" cargo build -q $flag)
    end=$(now)
    echo "$end - $start" | bc
}

echo "| crate | lines | dev build (s) | release build (s) |"
echo "|---|---|---|---|"
for spec in model-spec/specs/*.toml $(ls "$work"/specs/synthetic*.toml | sort -V); do
    name=$(basename "$spec" .toml)
    lines=$(crate_for "$spec" "$name")
    dev=$(time_build "$work/crates/$name" dev)
    rel=$(time_build "$work/crates/$name" release)
    echo "| $name | $lines | $dev | $rel |"
done

[ "${SKIP_EXAMPLE:-0}" = 1 ] && exit 0
# Incremental rebuild of the build-time example after a one-line spec change
# (incremental compilation on, as in a user's dev build).
spec=examples/build-time/vehicle.toml
cp "$spec" "$work/vehicle.toml.orig"
trap 'cp "$work/vehicle.toml.orig" "$root/$spec"' EXIT
cargo build -q -p build-time-example
# The description line: it reaches the generated module's documentation.
sed -i 's/^description = "\(.*\)"$/description = "\1 (edited)"/' "$spec"
start=$(now)
cargo build -q -p build-time-example
end=$(now)
echo "build-time example, incremental rebuild after a one-line spec change (dev): $(echo "$end - $start" | bc) s"
