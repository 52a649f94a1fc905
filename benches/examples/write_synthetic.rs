//! Writes the synthetic specs of `benchmarks::synthetic` (`k` groups of the
//! six paper tyres) as TOML files, for the compile-time measurement
//! (`benches/compile-time.sh`): `write_synthetic DIR GROUPS...` writes
//! `DIR/synthetic<6k>.toml` for each `k`.

fn main() -> std::process::ExitCode {
    let mut args = std::env::args().skip(1);
    let Some(dir) = args.next() else {
        eprintln!("usage: write_synthetic DIR GROUPS...");
        return std::process::ExitCode::FAILURE;
    };
    for groups in args {
        let Ok(k) = groups.parse::<usize>() else {
            eprintln!("`{groups}` is not a number of tyre groups");
            return std::process::ExitCode::FAILURE;
        };
        let path = std::path::Path::new(&dir).join(format!("synthetic{}.toml", 6 * k));
        if let Err(e) = std::fs::write(&path, benchmarks::synthetic::spec_text(k)) {
            eprintln!("cannot write {}: {e}", path.display());
            return std::process::ExitCode::FAILURE;
        }
    }
    std::process::ExitCode::SUCCESS
}
