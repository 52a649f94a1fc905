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
    /// Model 1's matrices M, C, K, C_nc, Cbar, the state matrix A and the modes at a speed.
    Linear {
        /// Spec file, or the name of an embedded spec (default: paper).
        spec: Option<String>,
        /// Forward speed (m/s), replacing the spec's speed parameter.
        #[arg(long, allow_negative_numbers = true)]
        speed: f64,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
        /// Override a parameter's value (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
    },
    /// Root locus of model 1 over a speed range, with the Vx -> infinity limit (eq. 13).
    Locus {
        /// Spec file, or the name of an embedded spec (default: paper).
        spec: Option<String>,
        /// First speed (m/s).
        #[arg(long, default_value_t = 4.0, allow_negative_numbers = true)]
        from: f64,
        /// Last speed (m/s), included when it lies on the grid.
        #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
        to: f64,
        /// Speed step (m/s).
        #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
        step: f64,
        /// Also write the tracks as CSV to this file.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
        /// Override a parameter's value (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
    },
    /// Simulate one model (1-4) from rest under a guideway input.
    Simulate {
        /// Spec file, or the name of an embedded spec (default: paper).
        spec: Option<String>,
        /// Model number (1-4, paper Table 1).
        #[arg(long)]
        model: u8,
        /// `lateral-step`, `combined-step`, or a CSV profile file (header `t,y_r,z_r,theta_r`).
        #[arg(long)]
        input: String,
        /// Forward speed (m/s), replacing the spec's speed parameter.
        #[arg(long, allow_negative_numbers = true)]
        speed: f64,
        /// End time (s).
        #[arg(long = "t-end", allow_negative_numbers = true)]
        t_end: f64,
        /// Output sample spacing (s).
        #[arg(
            long = "output-step",
            default_value_t = 1e-3,
            allow_negative_numbers = true
        )]
        output_step: f64,
        /// Relative tolerance of the integrator.
        #[arg(long, default_value_t = 1e-8, allow_negative_numbers = true)]
        rtol: f64,
        /// Also write the time series as CSV to this file.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Print JSON instead of the summary.
        #[arg(long)]
        json: bool,
        /// Override a parameter's value (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
    },
    /// Reproduce the paper's section 5 (modes, root locus, transients, Tables 2-3) as a report.
    Study {
        /// Spec file, or the name of an embedded spec (default: paper).
        spec: Option<String>,
        /// Output directory of the report, figures and data.
        #[arg(long, default_value = "study")]
        out: PathBuf,
        /// Override a parameter's value (repeatable).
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
            commands::write_stdout(&commands::equations::run(
                spec.as_deref(),
                model,
                format,
                &set,
            )?)
        }
        Command::Linear {
            spec,
            speed,
            json,
            set,
        } => commands::write_stdout(&commands::linear::run(spec.as_deref(), &set, speed, json)?),
        Command::Locus {
            spec,
            from,
            to,
            step,
            csv,
            json,
            set,
        } => {
            let range = commands::locus::SpeedRange { from, to, step };
            commands::write_stdout(&commands::locus::run(
                spec.as_deref(),
                &set,
                range,
                csv.as_deref(),
                json,
            )?)
        }
        Command::Simulate {
            spec,
            model,
            input,
            speed,
            t_end,
            output_step,
            rtol,
            csv,
            json,
            set,
        } => {
            let args = commands::simulate::SimulateArgs {
                model,
                input,
                speed,
                t_end,
                output_step,
                rtol,
            };
            commands::write_stdout(&commands::simulate::run(
                spec.as_deref(),
                &set,
                &args,
                csv.as_deref(),
                json,
            )?)
        }
        Command::Study { spec, out, set } => {
            let outcome = commands::study::run(spec.as_deref(), &set, &out)?;
            commands::write_stdout(&format!(
                "wrote {}\n\n{}\n",
                outcome.report.display(),
                outcome.summary
            ))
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
