//! Loading a spec from TOML text or a file: parse, deserialize, validate;
//! and mapping positions in an expression string back into the file.

use crate::compose::{compose, error_in, locate, InstanceRegion};
use crate::diagnostic::SpecError;
use crate::source::SourceFile;
use crate::toml_error::toml_error;
use crate::types::{Component, Expr, Spec};
use crate::validate;
use std::ops::Range;
use std::path::Path;
use std::sync::Arc;

/// A spec that parsed and passed structural validation, with its source text
/// for later diagnostics.
#[derive(Debug, Clone)]
pub struct LoadedSpec {
    /// The file the spec was read from.
    pub source: Arc<SourceFile>,
    /// The spec; every span in it indexes into `source.text`, or, for the
    /// items an instance brought, into that instance's range of the span
    /// space (see [`LoadedSpec::instances`]).
    pub spec: Spec,
    /// The instances flattened into `spec` (docs/spec.md section 10), in
    /// order; empty for a spec without `[[instances]]`.
    pub instances: Vec<InstanceRegion>,
}

impl LoadedSpec {
    /// A diagnostic pointing at the byte range `span` of this spec's file.
    ///
    /// The generator uses it for expression errors, with a span obtained from
    /// [`LoadedSpec::expr_offset`].
    pub fn error_at(
        &self,
        span: Range<usize>,
        message: impl Into<String>,
        help: Option<String>,
    ) -> SpecError {
        error_in(&self.source, &self.instances, span, message, help)
    }

    /// The text a span of the spec covers (in its template for an instance's
    /// item), if the span is within its file.
    pub fn text_at(&self, span: Range<usize>) -> Option<&str> {
        let (file, local, _) = locate(&self.source, &self.instances, span);
        file.text.get(local)
    }

    /// The instance a span belongs to, `None` for the spec's own items.
    pub fn instance_at(&self, span: Range<usize>) -> Option<&InstanceRegion> {
        locate(&self.source, &self.instances, span).2
    }

    /// How an identifier written at `span` is named in the flattened spec:
    /// through its instance's renames, or as written.
    pub fn resolved_name<'a>(&'a self, span: Range<usize>, name: &'a str) -> &'a str {
        match self.instance_at(span) {
            Some(r) => r.renames.get(name).map_or(name, String::as_str),
            None => name,
        }
    }

    /// The station (x offset) of the instance a span belongs to.
    pub fn station_at(&self, span: Range<usize>) -> Option<&Component> {
        self.instance_at(span).and_then(|r| r.station.as_ref())
    }

    /// The instance that brought body `name`, if any.
    pub fn instance_of_body(&self, name: &str) -> Option<&InstanceRegion> {
        self.instances
            .iter()
            .find(|r| r.bodies.iter().any(|b| b == name))
    }

    /// Every file the spec was read from: its own, then each template once
    /// (a build script reruns when any of them changes).
    pub fn files(&self) -> Vec<&str> {
        let mut out = vec![self.source.name.as_str()];
        for r in &self.instances {
            if !out.contains(&r.template.name.as_str()) {
                out.push(r.template.name.as_str());
            }
        }
        out
    }

    /// Maps the byte range `offset_in_string .. offset_in_string + len` of an
    /// expression string's *value* to the byte range of the file.
    ///
    /// The opening delimiter (`"`, `'`, `"""` or `'''`, and the newline TOML
    /// trims right after a multi-line delimiter) is skipped. Literal strings
    /// map exactly. For basic strings the escapes `\b \t \n \f \r \e \" \\`,
    /// `\xHH`, `\uXXXX` and `\UXXXXXXXX` are accounted for; a line-ending
    /// backslash of a multi-line basic string (and any exotic input) makes
    /// the mapping approximate. The result never leaves the expression's span.
    pub fn expr_offset(&self, expr: &Expr, offset_in_string: usize, len: usize) -> Range<usize> {
        let span = expr.span();
        let Some(raw) = self.text_at(span.clone()) else {
            return span;
        };
        let (open, basic) = if raw.starts_with("\"\"\"") {
            (3, true)
        } else if raw.starts_with("'''") {
            (3, false)
        } else if raw.starts_with('"') {
            (1, true)
        } else if raw.starts_with('\'') {
            (1, false)
        } else {
            // Not a string (should not happen for an `Expr`): map directly.
            let start = (span.start + offset_in_string).min(span.end);
            let end = (start + len).min(span.end);
            return start..end;
        };
        let mut body_start = open;
        let after_open = raw.get(open..).unwrap_or("");
        if open == 3 {
            if after_open.starts_with("\r\n") {
                body_start += 2;
            } else if after_open.starts_with('\n') {
                body_start += 1;
            }
        }
        let body_end = raw.len().saturating_sub(open).max(body_start);
        let body = raw.get(body_start..body_end).unwrap_or("");
        let to_raw = |value_offset: usize| -> usize {
            let local = if basic {
                basic_value_to_raw(body, value_offset)
            } else {
                value_offset.min(body.len())
            };
            span.start + body_start + local
        };
        let start = to_raw(offset_in_string);
        let end = to_raw(offset_in_string.saturating_add(len)).max(start);
        start..end
    }
}

/// Byte offset in the raw body of a basic string of the character that is
/// at byte `value_offset` of the decoded value.
fn basic_value_to_raw(body: &str, value_offset: usize) -> usize {
    let bytes = body.as_bytes();
    let mut raw = 0;
    let mut decoded = 0;
    while raw < bytes.len() && decoded < value_offset {
        if bytes[raw] == b'\\' && raw + 1 < bytes.len() {
            let (raw_len, dec_len) = match bytes[raw + 1] {
                b'x' => escape_len(body, raw, 2),
                b'u' => escape_len(body, raw, 4),
                b'U' => escape_len(body, raw, 8),
                b'\n' | b'\r' | b' ' | b'\t' => {
                    // Line-ending backslash: skip all following whitespace.
                    let skip = body[raw + 1..]
                        .find(|c: char| !c.is_whitespace())
                        .unwrap_or(body.len() - raw - 1);
                    (1 + skip, 0)
                }
                _ => (2, 1),
            };
            raw += raw_len;
            decoded += dec_len;
            while raw < bytes.len() && !body.is_char_boundary(raw) {
                raw += 1;
            }
        } else {
            let ch_len = body[raw..].chars().next().map_or(1, char::len_utf8);
            raw += ch_len;
            decoded += ch_len;
        }
    }
    raw.min(body.len())
}

/// Raw and decoded lengths of a `\x`, `\u` or `\U` escape with `digits` hex
/// digits starting at byte `at` of `body`.
fn escape_len(body: &str, at: usize, digits: usize) -> (usize, usize) {
    let hex = body.get(at + 2..at + 2 + digits);
    let decoded = hex
        .and_then(|h| u32::from_str_radix(h, 16).ok())
        .and_then(char::from_u32)
        .map_or(1, char::len_utf8);
    ((2 + digits).min(body.len() - at), decoded)
}

/// Parses, deserializes and validates a spec given as text; `name` is the
/// file name diagnostics report.
///
/// A spec with `[[instances]]` (a train) has its templates loaded and
/// flattened into it (docs/spec.md section 10): a template named like an
/// embedded spec (`full_vehicle`) is that spec, a path (containing `/` or
/// ending in `.toml`) is read relative to the directory of `name` (for an
/// embedded assembly, `<embedded>/`, from the embedded specs).
pub fn load_str(name: &str, text: &str) -> Result<LoadedSpec, SpecError> {
    let source = Arc::new(SourceFile {
        name: name.to_string(),
        text: text.to_string(),
    });
    let spec = parse(&source)?;
    let mut load_template = |template: &toml::Spanned<String>| load_template(&source, template);
    let (spec, instances) = compose(&source, spec, &mut load_template)?;
    validate::validate(&source, &instances, &spec)?;
    Ok(LoadedSpec {
        source,
        spec,
        instances,
    })
}

/// The template files a spec file's `[[instances]]` name (paths resolved
/// as loading resolves them; embedded templates are no files), read
/// without validating anything: what a command must not write over besides
/// the spec itself. A file that does not parse names none.
pub fn template_files(path: &Path) -> Vec<std::path::PathBuf> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Vec::new();
    };
    let Ok(table) = toml::from_str::<toml::Table>(&text) else {
        return Vec::new();
    };
    let dir = path.parent().unwrap_or_else(|| Path::new(""));
    table
        .get("instances")
        .and_then(toml::Value::as_array)
        .into_iter()
        .flatten()
        .filter_map(|i| i.get("template").and_then(toml::Value::as_str))
        .filter(|t| t.contains('/') || t.ends_with(".toml"))
        .map(|t| dir.join(t))
        .collect()
}

/// The TOML of a spec file, deserialized.
fn parse(source: &Arc<SourceFile>) -> Result<Spec, SpecError> {
    toml::from_str::<Spec>(&source.text).map_err(|e| toml_error(source, &e))
}

/// The template an instance of the spec in `including` names, loaded and
/// validated as a spec of its own; a template with instances of its own is
/// refused (so loading never recurses).
fn load_template(
    including: &Arc<SourceFile>,
    template: &toml::Spanned<String>,
) -> Result<LoadedSpec, SpecError> {
    let named = template.get_ref();
    let refuse = |message: String, help: String| {
        SpecError::at(including, template.span(), message, Some(help))
    };
    let is_path = named.contains('/') || named.ends_with(".toml");
    let embedded_dir = including.name.starts_with("<embedded>/");
    let (file_name, text) = if !is_path || embedded_dir {
        let stem = named.trim_start_matches("./").trim_end_matches(".toml");
        match crate::embedded::EMBEDDED_SPECS
            .iter()
            .find(|(n, _)| *n == stem)
        {
            Some((n, text)) => (format!("<embedded>/{n}.toml"), text.to_string()),
            None => {
                let names: Vec<&str> = crate::embedded::EMBEDDED_SPECS
                    .iter()
                    .map(|(n, _)| *n)
                    .collect();
                return Err(refuse(
                    format!("there is no embedded spec `{stem}` to use as a template"),
                    format!(
                        "the embedded specs are {}; a template file is named by a path (`./car.toml`)",
                        crate::suggest::list(&names)
                    ),
                ));
            }
        }
    } else {
        let dir = Path::new(&including.name)
            .parent()
            .unwrap_or_else(|| Path::new(""));
        let path = dir.join(named);
        match std::fs::read_to_string(&path) {
            Ok(text) => (path.display().to_string(), text),
            Err(e) => {
                return Err(refuse(
                    format!("cannot read the template `{}`: {e}", path.display()),
                    "a template's path is relative to the file that names it".to_string(),
                ))
            }
        }
    };
    let source = Arc::new(SourceFile {
        name: file_name,
        text,
    });
    let spec = parse(&source)?;
    if !spec.instances.is_empty() {
        return Err(refuse(
            format!("the template `{named}` has instances of its own"),
            "a template is one sub-assembly (a car); instance every car in the train itself"
                .to_string(),
        ));
    }
    validate::validate(&source, &[], &spec)?;
    Ok(LoadedSpec {
        source,
        spec,
        instances: Vec::new(),
    })
}

/// Reads, parses and validates a spec file. An IO error becomes a
/// [`SpecError`] without span naming the path.
pub fn load_file(path: &Path) -> Result<LoadedSpec, SpecError> {
    match std::fs::read_to_string(path) {
        Ok(text) => load_str(&path.display().to_string(), &text),
        Err(e) => Err(SpecError::general(
            format!("cannot read spec file `{}`: {e}", path.display()),
            None,
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{assert_error, edit, mini, MINI};
    use crate::types::Component;
    use toml::Spanned;

    #[test]
    fn mini_loads_and_numbers_keep_spans() {
        let s = mini();
        assert_eq!(s.parameter_value("V"), Some(10.0));
        let t = &s.spec.tyres[0];
        match &t.contact.get_ref()[&crate::types::Axis::Z] {
            Component::Number(n) => {
                assert_eq!(*n.get_ref(), -1.0);
                assert_eq!(&MINI[n.span()], "-1");
            }
            Component::Expr(_) => panic!("number expected"),
        }
    }

    #[test]
    fn expr_offset_maps_into_the_file() {
        let s = mini();
        let t = &s.spec.tyres[0];
        // basic string
        let r = s.expr_offset(&t.stiffness, 0, 2);
        assert_eq!(&MINI[r], "kp");
        // literal string
        let r = s.expr_offset(&t.damping, 3, 4);
        assert_eq!(&MINI[r], "1e-3");
        // multi-line basic string, leading newline trimmed
        let crate::types::SlipKinematics::Given { velocity } = &t.slip else {
            panic!("given expected")
        };
        assert_eq!(velocity.get_ref(), "ydot + 2*y");
        let r = s.expr_offset(velocity, 7, 3);
        assert_eq!(&MINI[r], "2*y");
        // out of range stays inside the span
        let r = s.expr_offset(&t.stiffness, 10, 10);
        assert!(r.end <= t.stiffness.span().end);
    }

    #[test]
    fn expr_offset_accounts_for_escapes() {
        let text = edit(r#"stiffness = "kp""#, r#"stiffness = "\u00e9 + \t kp""#);
        let s = load_str("t.toml", &text).unwrap();
        let e = &s.spec.tyres[0].stiffness;
        let off = e.get_ref().find("kp").unwrap();
        let r = s.expr_offset(e, off, 2);
        assert_eq!(&text[r], "kp");
    }

    #[test]
    fn expr_offset_never_panics_and_stays_in_the_span() {
        let text = edit(
            r#"stiffness = "kp""#,
            r#"stiffness = "\uZZé\x4 \U0001F600 \\ é\""#,
        );
        let s = load_str("t.toml", &text);
        // `\uZZ` is not a valid escape: TOML rejects it, and that is fine.
        assert!(s.is_err());
        let text = edit(
            r#"stiffness = "kp""#,
            "stiffness = \"\"\"\\\n   é\\U0001F600\\\\\"\"\"",
        );
        let s = load_str("t.toml", &text).unwrap();
        let e = &s.spec.tyres[0].stiffness;
        let span = e.span();
        for off in 0..20 {
            for len in 0..20 {
                let r = s.expr_offset(e, off, len);
                assert!(r.start >= span.start && r.end <= span.end && r.start <= r.end);
                assert!(text.get(r).is_some());
            }
        }
        let fake = Spanned::new(3..4, "x".to_string());
        let _ = s.expr_offset(&fake, 5, 5);
        let fake = Spanned::new(10_000..20_000, "x".to_string());
        let _ = s.expr_offset(&fake, 5, 5);
    }

    #[test]
    fn error_at_points_into_the_file() {
        let s = mini();
        let e = &s.spec.body.as_ref().unwrap().mass;
        let err = s.error_at(s.expr_offset(e, 0, 3), "not a symbol", None);
        let loc = err.location().unwrap();
        assert_eq!((loc.line, loc.column), (23, 9));
        assert_eq!(err.to_string(), "mini.toml:23:9: not a symbol");
    }

    #[test]
    fn unknown_cornering_kind() {
        let text = edit(r#"kind = "constant""#, r#"kind = "linear""#);
        let e = assert_error(
            &text,
            "unknown variant `linear`, expected `constant` or `load-dependent`",
            34,
            22,
        );
        assert!(e
            .help()
            .unwrap()
            .starts_with("expected `constant` or `load-dependent`"));
    }

    #[test]
    fn cornering_fields_must_match_kind() {
        let text = edit(r#"value = "1e5""#, r#"c1 = "1e5""#);
        assert_error(
            &text,
            "a cornering law of `kind = \"constant\"` takes only `value` \
             (`c1` and `c2` belong to `kind = \"load-dependent\"`)",
            34,
            13,
        );
    }

    #[test]
    fn slip_given_needs_velocity() {
        let text = edit(
            "slip = { kinematics = \"given\", velocity = \"\"\"\nydot + 2*y\"\"\" }",
            "slip = { kinematics = \"given\" }",
        );
        assert_error(
            &text,
            "`kinematics = \"given\"` needs `velocity = \"<expression>\"`",
            35,
            8,
        );
    }

    #[test]
    fn load_file_reports_io_errors_without_span() {
        let e = load_file(Path::new("/nonexistent/spec.toml")).unwrap_err();
        assert!(e.location().is_none());
        assert!(
            e.message()
                .starts_with("cannot read spec file `/nonexistent/spec.toml`"),
            "{}",
            e.message()
        );
    }

    #[test]
    fn load_file_reads_a_file() {
        let dir = std::env::temp_dir().join(format!("model-spec-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("mini.toml");
        std::fs::write(&path, MINI).unwrap();
        let s = load_file(&path).unwrap();
        assert_eq!(s.source.name, path.display().to_string());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn render_has_no_ansi_and_names_the_location() {
        let text = edit("value = 10\n", "value = 10\nunits = \"m/s\"\n");
        let e = load_str("t.toml", &text).unwrap_err();
        let r = e.render(false);
        assert!(!r.contains('\u{1b}'), "{r}");
        assert!(r.contains("t.toml:13:1"), "{r}");
        assert!(r.contains("did you mean `unit`?"), "{r}");
        insta::assert_snapshot!(r);
    }

    #[test]
    fn no_panic_on_odd_inputs() {
        for text in [
            "",
            "\u{feff}",
            "name = 1",
            "[[tyres]]\ncontact = {}",
            "name = \"é\"\nspeed = \"é\"",
            "x = \"\\uZZZZ\"",
        ] {
            assert!(load_str("t.toml", text).is_err());
        }
    }
}
