//! `monorail equations`: the derived equations, readable beside the paper.

use super::CommandError;
use crate::spec_arg;
use generator::equations::{listing, Format};
use generator::{derive, ModelKind};

/// Prints the listing of one model (or all) of a spec.
pub fn run(
    spec: Option<&str>,
    model: Option<u8>,
    format: Format,
    overrides: &[String],
) -> Result<String, CommandError> {
    let spec = spec_arg::load(spec, overrides)?;
    let derivation = derive(&spec)?;
    let models = match model {
        Some(n) => {
            ModelKind::from_number(n).ok_or_else(|| {
                CommandError::usage(
                    format!("there is no model {n}"),
                    "models are numbered 1 to 4 (paper Table 1)",
                )
            })?;
            vec![n]
        }
        None => Vec::new(),
    };
    Ok(listing(&derivation, &models, format))
}
