//! Which spec a command works on: a file, or one of the embedded specs, with
//! `--set NAME=VALUE` overrides applied.

use model_spec::{embedded_spec, load_file, LoadedSpec, SpecError, EMBEDDED_SPECS};
use std::path::Path;

/// The spec a command runs on when none is given.
pub const DEFAULT_SPEC: &str = "paper";

/// Loads `arg` (a path, or the name of an embedded spec) and applies overrides.
pub fn load(arg: Option<&str>, overrides: &[String]) -> Result<LoadedSpec, SpecError> {
    let name = arg.unwrap_or(DEFAULT_SPEC);
    let mut spec = if Path::new(name).is_file() {
        load_file(Path::new(name))?
    } else {
        match embedded_spec(name) {
            Some(spec) => spec?,
            None => {
                let known: Vec<&str> = EMBEDDED_SPECS.iter().map(|(n, _)| *n).collect();
                return Err(SpecError::general(
                    format!("`{name}` is neither a spec file nor an embedded spec"),
                    Some(format!(
                        "give a path to a .toml spec, or one of: {}",
                        known.join(", ")
                    )),
                ));
            }
        }
    };
    apply_overrides(&mut spec, overrides)?;
    Ok(spec)
}

/// Applies `NAME=VALUE` overrides in order.
pub fn apply_overrides(spec: &mut LoadedSpec, overrides: &[String]) -> Result<(), SpecError> {
    for o in overrides {
        let Some((name, value)) = o.split_once('=') else {
            return Err(SpecError::general(
                format!("`--set {o}` is not of the form NAME=VALUE"),
                Some("for example `--set Vx=25`".into()),
            ));
        };
        let value: f64 = value.trim().parse().map_err(|_| {
            SpecError::general(
                format!("`--set {o}`: `{}` is not a number", value.trim()),
                Some("for example `--set Vx=25`".into()),
            )
        })?;
        spec.set_parameter(name.trim(), value)?;
    }
    Ok(())
}
