//! Generates the four models of the shipped full vehicle and of `twin.toml`
//! twice into `OUT_DIR`: with the bogies side by side on two-lane vectors
//! (`lanes/`, what `monorail generate` writes) and as scalar code only
//! (`scalar/`).

use generator::builder::Builder;
use std::path::PathBuf;

fn main() {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").unwrap_or_default());
    let specs = ["../../model-spec/specs/full_vehicle.toml", "twin.toml"];
    for (dir, lanes) in [("lanes", true), ("scalar", false)] {
        let result = Builder::new()
            .specs(specs)
            .lanes(lanes)
            .out_dir(out.join(dir))
            .compile();
        if let Err(e) = result {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}
