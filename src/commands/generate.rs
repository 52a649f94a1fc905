//! `monorail generate`: writes the generated Rust of specs, or checks that the
//! files on disk are what the generator produces now.

use super::CommandError;
use crate::spec_arg;
use generator::{derive, emit_spec, EmitOptions};
use model_spec::EMBEDDED_SPECS;
use std::path::{Path, PathBuf};

/// The command that regenerates the checked-in files, for headers and errors.
pub const REGENERATE: &str = "cargo run -- generate";

/// Where the checked-in generated modules live, relative to the workspace root.
pub const DEFAULT_OUT: &str = "generated/src";

/// A generated module: its file name and contents.
pub struct GeneratedFile {
    pub file_name: String,
    pub contents: String,
}

/// Generates the module of one spec.
pub fn generate_one(
    spec_name: Option<&str>,
    overrides: &[String],
) -> Result<GeneratedFile, CommandError> {
    let spec = spec_arg::load(spec_name, overrides)?;
    let derivation = derive(&spec)?;
    let options = EmitOptions {
        regenerate_command: REGENERATE.into(),
        ..EmitOptions::default()
    };
    let contents = emit_spec(&derivation, &options)?;
    Ok(GeneratedFile {
        file_name: format!("{}.rs", derivation.vehicle.name),
        contents,
    })
}

/// The modules of every embedded spec (what `generated/` holds).
pub fn generate_embedded() -> Result<Vec<GeneratedFile>, CommandError> {
    EMBEDDED_SPECS
        .iter()
        .map(|(name, _)| generate_one(Some(name), &[]))
        .collect()
}

/// Runs the command; returns the names of stale files with `--check`.
pub fn run(
    spec: Option<&str>,
    out: Option<&Path>,
    check: bool,
    overrides: &[String],
) -> Result<(), CommandError> {
    let files = match spec {
        Some(_) => vec![generate_one(spec, overrides)?],
        None if overrides.is_empty() => generate_embedded()?,
        None => vec![generate_one(None, overrides)?],
    };
    let out: PathBuf = out.map_or_else(|| PathBuf::from(DEFAULT_OUT), Path::to_path_buf);
    let mut stale = Vec::new();
    for f in &files {
        let path = out.join(&f.file_name);
        let current = std::fs::read_to_string(&path).ok();
        if current.as_deref() == Some(f.contents.as_str()) {
            continue;
        }
        if check {
            stale.push(path.display().to_string());
        } else {
            std::fs::create_dir_all(&out)
                .and_then(|()| std::fs::write(&path, &f.contents))
                .map_err(|source| CommandError::Io {
                    path: path.display().to_string(),
                    source,
                })?;
            super::write_stdout(&format!("wrote {}\n", path.display()))?;
        }
    }
    if !stale.is_empty() {
        return Err(CommandError::usage(
            format!("generated files are stale: {}", stale.join(", ")),
            format!("regenerate them with `{REGENERATE}`"),
        ));
    }
    if check {
        super::write_stdout(&format!("{} generated file(s) up to date\n", files.len()))?;
    }
    Ok(())
}
