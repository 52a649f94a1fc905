//! `monorail sweep`: a design study, one simulation and/or linear analysis
//! per point of a plan (a TOML grid, list or sample, or a CSV table of
//! points), across every core, written as one CSV table of summaries
//! ([`crate::sweep`], format in `docs/sweep.md`).

use super::CommandError;
use crate::report::write_file_noting;
use crate::session::Session;
use crate::sweep::{read_plan, run as run_sweep, to_csv, Cell};

/// The command line's options for what each point runs; they override the
/// plan's `[simulate]` settings and add `[linear]`.
#[derive(Debug, Clone, Default, PartialEq, clap::Args)]
pub struct SweepArgs {
    /// Plan: `.toml` ([grid], [[points]] or [sample]) or `.csv` (a header of
    /// parameter names, one point per row).
    #[arg(long)]
    pub plan: std::path::PathBuf,
    /// Output CSV table, one row per point.
    #[arg(long)]
    pub out: std::path::PathBuf,
    /// Simulate this model (1-4) at each point (overrides the plan's).
    #[arg(long)]
    pub model: Option<u8>,
    /// Guideway input of the simulations (overrides the plan's; default lateral-step).
    #[arg(long)]
    pub input: Option<String>,
    /// End time of the simulations (s; overrides the plan's; default 2).
    #[arg(long = "t-end", allow_hyphen_values = true)]
    pub t_end: Option<f64>,
    /// Also compute model 1's modes at each point (least damping ratio, unstable modes).
    #[arg(long)]
    pub linear: bool,
    /// Worker threads (default: every core; 1 runs serially).
    #[arg(long)]
    pub jobs: Option<usize>,
}

/// Runs the sweep, writes the table and returns what it prints.
pub fn run(
    spec: Option<&str>,
    overrides: &[String],
    args: &SweepArgs,
) -> Result<String, CommandError> {
    if args.jobs == Some(0) {
        return Err(CommandError::usage(
            "--jobs must be at least 1",
            "e.g. `--jobs 2`, or leave it out to use every core",
        ));
    }
    // No output over an input, checked before any work: the plan, the spec
    // and `--input`, then the plan's own profile once the plan is read.
    let out = [("--out", Some(args.out.as_path()))];
    let mut inputs: Vec<super::InputFile> = vec![("the plan", args.plan.as_path())];
    if let Some(file) = super::spec_file(spec) {
        inputs.push(("the spec being swept", file));
    }
    if let Some(profile) = args.input.as_deref().map(std::path::Path::new) {
        inputs.push(("the guideway profile", profile));
    }
    super::check_outputs(&inputs, &out)?;
    let mut plan = read_plan(&args.plan)?;
    if let Some(sim) = &plan.analyses.simulate {
        let profile = std::path::Path::new(&sim.input);
        super::check_outputs(&[("the plan's guideway profile", profile)], &out)?;
    }
    if args.model.is_some() || args.input.is_some() || args.t_end.is_some() {
        let mut sim = plan.analyses.simulate.take().unwrap_or_default();
        if let Some(m) = args.model {
            sim.model = m;
        }
        if let Some(i) = &args.input {
            sim.input = i.clone();
        }
        if let Some(t) = args.t_end {
            sim.t_end = t;
        }
        plan.analyses.simulate = Some(sim);
    }
    plan.analyses.linear |= args.linear;
    let session = Session::open(spec, overrides)?;
    crate::sweep::check_plan_parameters(&session, &plan, &args.plan)?;
    let rows = run_sweep(&session, &plan, args.jobs)?;
    let note = write_file_noting(&args.out, &to_csv(&session, &plan, &rows)?)?;
    let failed: Vec<_> = rows
        .iter()
        .filter_map(|r| match r.cells.first() {
            Some(Cell::Text(e)) => Some((r.point, e)),
            _ => None,
        })
        .collect();
    let mut text = format!("{note}: {} points, {} failed\n", rows.len(), failed.len());
    if let Some((point, e)) = failed.first() {
        text.push_str(&format!("first failure, point {point}: {e}\n"));
    }
    Ok(text)
}
