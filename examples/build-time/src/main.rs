//! The build-time example: `build.rs` generates the model of `vehicle.toml`
//! (a suspended monorail bogie with unilateral side contacts) into `OUT_DIR`;
//! this program includes it, simulates the complete model (model 4) under the
//! paper's lateral step and prints a summary of the tyre forces.
//!
//! Run with `cargo run -p build-time-example`.

use runtime::input::lateral_step;
use runtime::simulate::{equilibrium_state, simulate, SimulationOptions};
use runtime::Model;
use std::process::ExitCode;

/// The module generated from `vehicle.toml` by `build.rs`. It needs no
/// `#[allow]`: the items the program does not use carry their own.
mod vehicle {
    include!(concat!(env!("OUT_DIR"), "/hanging_bogie.rs"));
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let params = vehicle::Params::default();
    let model = vehicle::Model4::new(params)?;
    // The linear matrices of model 1, to show they are there too.
    let matrices = vehicle::Matrices::new(&params)?;
    println!(
        "{} model 4 at Vx = {} m/s; model-1 stiffness K_yy = {:.4e} N/m",
        model.description().spec,
        params.Vx,
        matrices.stiffness[0][0]
    );

    let step = lateral_step(&model.description().coordinates)?;
    let options = SimulationOptions {
        t_end: 1.5,
        ..SimulationOptions::default()
    };
    let x0 = equilibrium_state(&model);
    let result = simulate(&model, &step, &x0, &options)?;

    println!("input: {}", result.input);
    println!(
        "{:>5} {:>16} {:>16} {:>18}",
        "tyre", "max F_r (N)", "min F_r (N)", "max |F_s| (N)"
    );
    for s in &result.summary {
        println!(
            "{:>5} {:>16.1} {:>16.1} {:>18.1}",
            s.tyre, s.max_radial_force, s.min_radial_force, s.max_abs_lateral_force
        );
    }
    if result.lift_off.is_empty() {
        println!("lift-off: none (every radial force stayed positive)");
    } else {
        for l in &result.lift_off {
            println!("lift-off: tyre {} at t = {:.4} s", l.tyre, l.time);
        }
    }
    println!(
        "integrator: {} rhs calls, {} accepted and {} rejected steps",
        result.stats.rhs_calls, result.stats.accepted_steps, result.stats.rejected_steps
    );
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
