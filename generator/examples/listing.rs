//! Prints the derived equations of an embedded spec (a development aid; the
//! command line's `monorail equations` does the same with more options).

fn main() {
    let name = std::env::args().nth(1).unwrap_or_else(|| "paper".into());
    match model_spec::embedded_spec(&name) {
        Some(Ok(spec)) => match generator::derive(&spec) {
            Ok(d) => print!(
                "{}",
                generator::equations::listing(&d, &[], generator::equations::Format::Text)
            ),
            Err(e) => eprint!("{}", e.render(false)),
        },
        Some(Err(e)) => eprint!("{}", e.render(false)),
        None => eprintln!("no embedded spec `{name}`"),
    }
}
