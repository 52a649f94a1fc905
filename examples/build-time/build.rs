//! Generates the Rust of `vehicle.toml` into `OUT_DIR` at build time.
//!
//! The builder prints `cargo::rerun-if-changed=vehicle.toml`, so cargo reruns
//! this script when the spec changes (or when this script or the generator
//! change), and it rewrites `$OUT_DIR/hanging_bogie.rs` only when the
//! generated code differs from what is there.

use generator::builder::Builder;

fn main() {
    let result = Builder::new()
        .spec("vehicle.toml")
        // Model 1 (linear, with its matrices) and model 4 (complete).
        .models(&[1, 4])
        .compile();
    if let Err(e) = result {
        // A spec error prints as the command line's diagnostic
        // (`vehicle.toml:LINE:COL: message`, the offending line underlined,
        // a help line), without colour codes. Cargo shows a failing build
        // script's stderr under `--- stderr`; exiting with status 1 instead
        // of panicking keeps the panic message and backtrace hint out of it.
        eprintln!("{e}");
        std::process::exit(1);
    }
}
