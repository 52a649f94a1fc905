//! The text of a spec file with the name it is reported under: what every
//! span of a spec, and every diagnostic, points into.

/// The text of a spec file and the name it is reported under.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SourceFile {
    /// The path as given to [`crate::load_file`] / [`crate::load_str`], or
    /// `<embedded>/<name>.toml` for the embedded specs.
    pub name: String,
    /// The whole file text; every span of the spec indexes into it.
    pub text: String,
}
