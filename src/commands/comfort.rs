//! `monorail comfort`: ISO 2631-1 weighted rms accelerations and Sperling's
//! ride index at named points of a body (default: the heaviest body's CoM
//! and its points above the other bodies) on an irregular guideway, from
//! the linear model swept over speed (spectral integration) and, with
//! `--model`, from a simulation on a realisation of the same spectra
//! (`docs/comfort.md`).

use super::CommandError;
use crate::comfort::{points_of, spectral, time_domain, ComfortInputs, ComfortValues, Realisation};
use crate::report::output::to_json;
use crate::report::write_file_noting;
use crate::session::Session;
use runtime::comfort::Irregularity;
use std::fmt::Write as _;
use std::path::PathBuf;

/// The command's options.
#[derive(Debug, Clone, clap::Args)]
pub struct ComfortArgs {
    /// First speed of the sweep (m/s).
    #[arg(long, default_value_t = 4.0)]
    pub from: f64,
    /// Last speed (m/s).
    #[arg(long, default_value_t = 30.0)]
    pub to: f64,
    /// Speed step (m/s).
    #[arg(long, default_value_t = 0.5)]
    pub step: f64,
    /// A point, `NAME=x,y,z` on the default body or `NAME@BODY=x,y,z`, in m
    /// from that body's CoM; repeatable. The default body is the spec's only
    /// body or, with several, the heaviest (mass at the --set parameters).
    /// Default points: its CoM and its points above every other body's
    /// station (on a car with bogies: above each bogie centre), at the CoM
    /// height.
    #[arg(long = "point")]
    pub points: Vec<String>,
    /// Vertical irregularity: `Phi(Omega0)` of `Phi0 (Omega/Omega0)^-w` (m^3/rad).
    #[arg(long, default_value_t = 1e-6)]
    pub phi0_vertical: f64,
    /// Lateral irregularity: `Phi(Omega0)` (m^3/rad).
    #[arg(long, default_value_t = 1e-6)]
    pub phi0_lateral: f64,
    /// Reference wavenumber `Omega0` (rad/m).
    #[arg(long, default_value_t = 1.0)]
    pub omega0: f64,
    /// Waviness `w` of the power law.
    #[arg(long, default_value_t = 2.0)]
    pub waviness: f64,
    /// Shortest wavelength of the irregularity (m).
    #[arg(long, default_value_t = 1.0)]
    pub lambda_min: f64,
    /// Longest wavelength (m).
    #[arg(long, default_value_t = 100.0)]
    pub lambda_max: f64,
    /// Frequencies of the spectral integration per speed.
    #[arg(long, default_value_t = 1000)]
    pub frequencies: usize,
    /// Also simulate this model (1-4) on a realisation, at --simulate-speed.
    #[arg(long)]
    pub model: Option<u8>,
    /// Speed of the simulation (m/s); default the spec's.
    #[arg(long)]
    pub simulate_speed: Option<f64>,
    /// Length of the simulated record (s), after a 2 s start.
    #[arg(long, default_value_t = 60.0)]
    pub duration: f64,
    /// Seed of the realisation.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write the sweep as CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// The largest waviness `w` of the power law (docs/limits.md).
pub const MAX_WAVINESS: f64 = 10.0;

impl ComfortArgs {
    /// The spectra and band, checked.
    pub fn inputs(&self) -> Result<ComfortInputs, CommandError> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(CommandError::usage(
                    format!("--{name} must be a positive finite number, got {v}"),
                    "see `monorail comfort --help` for the defaults",
                ))
            }
        };
        if !(self.waviness > 0.0 && self.waviness <= MAX_WAVINESS) {
            return Err(CommandError::usage(
                format!(
                    "--waviness must be in (0, {MAX_WAVINESS}], got {}",
                    self.waviness
                ),
                "an irregularity's power falls with the wavenumber, `(Omega/Omega0)^-w` with w \
                 about 2 to 3.5 for guideways and roads (default 2); beyond 10 the power at the \
                 long wavelengths overflows (docs/limits.md)",
            ));
        }
        let law = |phi0: f64| -> Result<Irregularity, CommandError> {
            Ok(Irregularity::PowerLaw {
                phi0,
                omega0: positive("omega0", self.omega0)?,
                waviness: self.waviness,
            })
        };
        let (lo, hi) = (
            positive("lambda-min", self.lambda_min)?,
            positive("lambda-max", self.lambda_max)?,
        );
        if lo >= hi {
            return Err(CommandError::usage(
                format!("--lambda-min ({lo} m) must be below --lambda-max ({hi} m)"),
                "e.g. `--lambda-min 1 --lambda-max 100`",
            ));
        }
        if !(self.frequencies >= 2 && self.frequencies <= 1_000_000) {
            return Err(CommandError::usage(
                format!("--frequencies must be 2 to 10^6, got {}", self.frequencies),
                "e.g. `--frequencies 1000`",
            ));
        }
        Ok(ComfortInputs {
            lateral: law(positive("phi0-lateral", self.phi0_lateral)?)?,
            vertical: law(positive("phi0-vertical", self.phi0_vertical)?)?,
            wavelengths: (lo, hi),
            frequencies: self.frequencies,
        })
    }
}

/// The command's document.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ComfortOut {
    /// The spectral sweep of model 1.
    pub spectral: Vec<ComfortValues>,
    /// The simulated record, when asked.
    pub simulated: Option<SimulatedOut>,
}

/// The simulation's numbers.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SimulatedOut {
    /// Which model.
    pub model: u8,
    /// The record length (s).
    pub duration: f64,
    /// The seed.
    pub seed: u64,
    /// One entry per point.
    pub values: Vec<ComfortValues>,
}

/// Runs the command and returns what it prints.
pub fn run(
    spec: Option<&str>,
    overrides: &[String],
    args: &ComfortArgs,
) -> Result<String, CommandError> {
    let files: Vec<super::InputFile> = super::spec_file(spec)
        .map(|f| ("the spec", f))
        .into_iter()
        .collect();
    super::check_outputs(&files, &[("--csv", args.csv.as_deref())])?;
    let inputs = args.inputs()?;
    // The record's limits before any work (as `simulate` checks its own).
    if args.model.is_some() {
        if !(args.duration.is_finite() && args.duration >= crate::comfort::MIN_RECORD_SECONDS) {
            return Err(CommandError::usage(
                format!(
                    "--duration must be at least {} s, got {}",
                    crate::comfort::MIN_RECORD_SECONDS,
                    args.duration
                ),
                "the spectrum is a Welch estimate over segments of 10.24 s (4096 samples); \
                 several give a steadier estimate, e.g. `--duration 60`",
            ));
        }
        crate::comfort::check_record(args.duration + 2.0, 0.0, 0.0, inputs.wavelengths.0)?;
    }
    let s = Session::open(spec, overrides)?;
    let speeds = crate::analysis::speed_grid(args.from, args.to, args.step)?;
    let points = points_of(&s, &args.points)?;
    if args.model.is_some() {
        let speed = args.simulate_speed.unwrap_or_else(|| s.speed());
        crate::analysis::check_speed(speed)?;
        crate::comfort::check_record(
            args.duration + 2.0,
            speed,
            crate::comfort::record_reach(&s)?,
            inputs.wavelengths.0,
        )?;
    }
    let sweep = spectral(&s, &speeds, &points, &inputs)?;
    let simulated = match args.model {
        None => None,
        Some(model) => {
            let speed = args.simulate_speed.unwrap_or_else(|| s.speed());
            let realisation = Realisation {
                duration: args.duration + 2.0,
                seed: args.seed,
                components: 1000,
            };
            let values = time_domain(&s, model, speed, &points, &inputs, &realisation)?;
            Some(SimulatedOut {
                model,
                duration: args.duration,
                seed: args.seed,
                values,
            })
        }
    };
    let mut note = String::new();
    if let Some(path) = &args.csv {
        let mut csv =
            String::from("speed,point,body,a_w_vertical,a_w_lateral,wz_vertical,wz_lateral\n");
        for v in &sweep {
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},{}",
                v.speed,
                v.point,
                v.body,
                v.a_w_vertical,
                v.a_w_lateral,
                v.wz_vertical,
                v.wz_lateral
            );
        }
        note = write_file_noting(path, &csv)? + "\n";
    }
    let out = ComfortOut {
        spectral: sweep,
        simulated,
    };
    if args.json {
        if !note.is_empty() {
            eprint!("{note}");
        }
        return to_json(&out);
    }
    let mut text = String::from(
        "Ride comfort of model 1 (spectral): a_w (ISO 2631-1, m/s^2) and Sperling's Wz\n\n  speed  point@body                     a_w z (Wk)  a_w y (Wd)  Wz z   Wz y\n",
    );
    for v in &out.spectral {
        let _ = writeln!(
            text,
            "  {:>5}  {:<30} {:>10.4}  {:>10.4}  {:>5.2}  {:>5.2}",
            v.speed,
            format!("{}@{}", v.point, v.body),
            v.a_w_vertical,
            v.a_w_lateral,
            v.wz_vertical,
            v.wz_lateral
        );
    }
    if let Some(sim) = &out.simulated {
        let _ = writeln!(
            text,
            "\nModel {} simulated, {} s record, seed {}:",
            sim.model, sim.duration, sim.seed
        );
        for v in &sim.values {
            let _ = writeln!(
                text,
                "  {:>5}  {:<30} {:>10.4}  {:>10.4}  {:>5.2}  {:>5.2}",
                v.speed,
                format!("{}@{}", v.point, v.body),
                v.a_w_vertical,
                v.a_w_lateral,
                v.wz_vertical,
                v.wz_lateral
            );
        }
    }
    Ok(text + &note)
}
