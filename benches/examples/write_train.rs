//! Writes the trains of `benchmarks::train` (full-vehicle cars written out
//! body by body, coupled) as TOML files, for measuring the command line on
//! them: `write_train DIR CARS...` writes `DIR/train<cars>.toml` for each count.

fn main() -> std::process::ExitCode {
    let mut args = std::env::args().skip(1);
    let Some(dir) = args.next() else {
        eprintln!("usage: write_train DIR CARS...");
        return std::process::ExitCode::FAILURE;
    };
    for cars in args {
        let Ok(n) = cars.parse::<usize>() else {
            eprintln!("`{cars}` is not a number of cars");
            return std::process::ExitCode::FAILURE;
        };
        let text = match benchmarks::train::train_text(n) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("{e}");
                return std::process::ExitCode::FAILURE;
            }
        };
        let path = std::path::Path::new(&dir).join(format!("train{n}.toml"));
        if let Err(e) = std::fs::write(&path, text) {
            eprintln!("cannot write {}: {e}", path.display());
            return std::process::ExitCode::FAILURE;
        }
    }
    std::process::ExitCode::SUCCESS
}
