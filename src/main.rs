//! `monorail`: generate, inspect and run vehicle models from a declarative spec.

use clap::{Parser, Subcommand, ValueEnum};
use monorail::commands::{self, CommandError};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "monorail",
    version,
    about = "Symbolic-to-code generator for the equations of motion of rubber-tyred guided vehicles"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum EquationFormat {
    Text,
    Latex,
}

#[derive(Subcommand)]
enum Command {
    /// Write the generated Rust of a spec (default: every embedded spec into generated/src).
    Generate {
        /// Spec file, or the name of an embedded spec.
        spec: Option<String>,
        /// Output directory.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Do not write: fail, naming each stale file, if any differs.
        #[arg(long)]
        check: bool,
        /// Override a parameter's value (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
    },
    /// Print the derived compressions, forces, generalised forces and model-1 matrices.
    Equations {
        /// Spec file, or the name of an embedded spec (default: paper).
        spec: Option<String>,
        /// Only this model (1-4).
        #[arg(long)]
        model: Option<u8>,
        #[arg(long, value_enum, default_value = "text")]
        format: EquationFormat,
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
    },
}

fn run(cli: Cli) -> Result<(), CommandError> {
    match cli.command {
        Command::Generate {
            spec,
            out,
            check,
            set,
        } => commands::generate::run(spec.as_deref(), out.as_deref(), check, &set),
        Command::Equations {
            spec,
            model,
            format,
            set,
        } => {
            let format = match format {
                EquationFormat::Text => generator::equations::Format::Text,
                EquationFormat::Latex => generator::equations::Format::Latex,
            };
            print!(
                "{}",
                commands::equations::run(spec.as_deref(), model, format, &set)?
            );
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            let color = std::io::IsTerminal::is_terminal(&std::io::stderr());
            eprint!("{}", err.render(color));
            ExitCode::FAILURE
        }
    }
}
