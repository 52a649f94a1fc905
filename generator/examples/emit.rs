//! Writes the generated module of an embedded spec to stdout, exactly as
//! `monorail generate` does (a development aid for working on the emitter).

fn main() {
    let name = std::env::args().nth(1).unwrap_or_else(|| "paper".into());
    let Some(Ok(spec)) = model_spec::embedded_spec(&name) else {
        eprintln!("no loadable embedded spec `{name}`");
        std::process::exit(1);
    };
    let options = generator::EmitOptions {
        regenerate_command: "cargo run -- generate".into(),
        ..generator::EmitOptions::default()
    };
    match generator::derive(&spec)
        .map_err(|e| e.render(false))
        .and_then(|d| generator::emit_spec(&d, &options).map_err(|e| e.to_string()))
    {
        Ok(code) => print!("{code}"),
        Err(e) => {
            eprint!("{e}");
            std::process::exit(1);
        }
    }
}
