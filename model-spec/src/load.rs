//! Loading a spec from TOML text or a file: parse, deserialize, validate.

use crate::diagnostic::SpecError;
use crate::types::{Expr, Spec};
use crate::validate;
use std::ops::Range;
use std::path::Path;
use std::sync::Arc;
use toml::Spanned;

/// The text of a spec file and the name it is reported under.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SourceFile {
    /// The path as given to [`load_file`] / [`load_str`], or
    /// `<embedded>/<name>.toml` for the embedded specs.
    pub name: String,
    /// The whole file text; every span of the spec indexes into it.
    pub text: String,
}

/// A spec that parsed and passed structural validation, with its source text
/// for later diagnostics.
#[derive(Debug, Clone)]
pub struct LoadedSpec {
    /// The file the spec was read from.
    pub source: Arc<SourceFile>,
    /// The spec; every span in it indexes into `source.text`.
    pub spec: Spec,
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
        SpecError::at(&self.source, span, message, help)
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
        let text = &self.source.text;
        let Some(raw) = text.get(span.clone()) else {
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

    /// Sets the value of a (non-derived) parameter: the CLI's
    /// `--set NAME=VALUE`.
    ///
    /// Errors (without source span) for an unknown name (suggesting the
    /// nearest parameter name), for a derived parameter, and for a
    /// non-finite value.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), SpecError> {
        if let Some(d) = self.spec.derived.iter().find(|d| d.name.get_ref() == name) {
            return Err(SpecError::general(
                format!(
                    "`{name}` is a derived parameter (`{name} = {}`) and cannot be set",
                    d.value.get_ref()
                ),
                Some("set the parameters it is computed from instead".to_string()),
            ));
        }
        let Some(param) = self
            .spec
            .parameters
            .iter_mut()
            .find(|p| p.name.get_ref() == name)
        else {
            let names: Vec<&str> = self
                .spec
                .parameters
                .iter()
                .map(|p| p.name.get_ref().as_str())
                .collect();
            let help = match nearest(name, &names) {
                Some(near) => format!("did you mean `{near}`?"),
                None => format!("the parameters are {}", list(&names)),
            };
            return Err(SpecError::general(
                format!("unknown parameter `{name}`"),
                Some(help),
            ));
        };
        if !value.is_finite() {
            return Err(SpecError::general(
                format!("the value of parameter `{name}` must be a finite number, got {value}"),
                None,
            ));
        }
        let span = match &param.value {
            Some(v) => v.span(),
            None => param.name.span(),
        };
        param.value = Some(Spanned::new(span, value));
        Ok(())
    }

    /// The value of a (non-derived) parameter; `None` for an unknown name
    /// and for derived parameters, which are expressions the generator
    /// evaluates.
    pub fn parameter_value(&self, name: &str) -> Option<f64> {
        self.spec
            .parameters
            .iter()
            .find(|p| p.name.get_ref() == name)
            .and_then(|p| p.value.as_ref())
            .map(|v| *v.get_ref())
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

/// The name in `candidates` closest to `name`, if any is close enough to be
/// a plausible misspelling.
pub(crate) fn nearest<'a>(name: &str, candidates: &[&'a str]) -> Option<&'a str> {
    let mut best: Option<(&str, f64)> = None;
    for &c in candidates {
        let score = strsim::jaro_winkler(name, c);
        let close = score >= 0.8 || strsim::levenshtein(name, c) <= 1;
        let better = match best {
            Some((_, s)) => score > s,
            None => true,
        };
        if close && better {
            best = Some((c, score));
        }
    }
    best.map(|(c, _)| c)
}

/// `` `a`, `b`, `c` ``.
pub(crate) fn list(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Parses, deserializes and validates a spec given as text; `name` is the
/// file name diagnostics report.
pub fn load_str(name: &str, text: &str) -> Result<LoadedSpec, SpecError> {
    let source = Arc::new(SourceFile {
        name: name.to_string(),
        text: text.to_string(),
    });
    let spec = match toml::from_str::<Spec>(text) {
        Ok(spec) => spec,
        Err(e) => return Err(toml_error(&source, &e)),
    };
    validate::validate(&source, &spec)?;
    Ok(LoadedSpec { source, spec })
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

/// Converts a TOML syntax or serde error into a diagnostic with a help line.
fn toml_error(source: &Arc<SourceFile>, e: &toml::de::Error) -> SpecError {
    let full = e.message().trim_end();
    // Syntax errors come as "invalid ...\nexpected ..."; keep the first line
    // as the message and the rest as help.
    let (message, rest) = match full.split_once('\n') {
        Some((first, rest)) => (first.trim_end().to_string(), Some(rest.trim().to_string())),
        None => (full.to_string(), None),
    };
    let found = e
        .span()
        .and_then(|span| source.text.get(span))
        .map(|t| t.trim().to_string());
    let message = clearer_message(message, found.as_deref());
    let help = rest
        .filter(|r| !r.is_empty())
        .or_else(|| help_for(&message));
    match e.span() {
        Some(span) => SpecError::at(source, span, message, help),
        None => SpecError::general(format!("{}: {message}", source.name), help),
    }
}

/// Rewords the few serde/TOML messages that speak Rust rather than TOML:
/// "expected f64" and the enum error "wanted string or table".
fn clearer_message(message: String, found: Option<&str>) -> String {
    if message == "wanted string or table" {
        return match found {
            Some(text) => format!("expected a name in quotes, found `{text}`"),
            None => "expected a name in quotes".to_string(),
        };
    }
    if message.starts_with("invalid type") {
        if let Some(head) = message.strip_suffix("expected f64") {
            return format!("{head}expected a number");
        }
    }
    message
}

/// The backticked words of a serde message, in order.
fn backticked(message: &str) -> Vec<&str> {
    message.split('`').skip(1).step_by(2).collect()
}

/// A help line for the common serde messages.
fn help_for(message: &str) -> Option<String> {
    let words = backticked(message);
    if message.starts_with("unknown field") {
        let (field, allowed) = words.split_first()?;
        return Some(match nearest(field, allowed) {
            Some(near) => format!("did you mean `{near}`?"),
            None => "remove the field or correct its spelling".to_string(),
        });
    }
    if message.starts_with("unknown variant") {
        let (variant, allowed) = words.split_first()?;
        if allowed.contains(&"load-dependent") {
            return Some(
                "expected `constant` or `load-dependent`: \
                 `{ kind = \"constant\", value = \"...\" }` or \
                 `{ kind = \"load-dependent\", c1 = \"...\", c2 = \"...\" }`"
                    .to_string(),
            );
        }
        if allowed.contains(&"given") {
            return Some(
                "slip `kinematics` is expected `rigid` (derived from the contact geometry) \
                 or `given` (with `velocity = \"...\"`)"
                    .to_string(),
            );
        }
        return Some(match nearest(variant, allowed) {
            Some(near) => format!("did you mean `{near}`?"),
            None => "check the spelling".to_string(),
        });
    }
    if message.starts_with("expected a name in quotes") {
        return Some(
            "this field takes one of a fixed set of names, as a string: e.g. \
             `motion = \"rotation\"`, `axis = \"x\"` (see docs/spec.md)"
                .to_string(),
        );
    }
    if message.starts_with("invalid type") && message.ends_with("expected a number") {
        return Some(
            "write a plain number such as `20.0`; a value given by an expression \
             belongs in `[[derived]]`"
                .to_string(),
        );
    }
    if message.starts_with("invalid basic string") || message.starts_with("invalid literal string")
    {
        return Some(
            "a string must be closed by its quote on the same line (use `\"\"\"` for \
             a multi-line string)"
                .to_string(),
        );
    }
    if message.starts_with("expected `.`, `=`") {
        return Some("a key must be followed by `=` and its value: `key = value`".to_string());
    }
    if message.starts_with("duplicate key") {
        return Some("a key may appear only once in a table; remove one of them".to_string());
    }
    if message.starts_with("missing field") {
        let field = words.first()?;
        return Some(format!("add `{field} = ...` to this table"));
    }
    None
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::types::Component;

    pub(crate) const MINI: &str = r#"name = "mini"
speed = "V"

[[coordinates]]
name = "y"
motion = "translation"
axis = "y"
input = "y_r"

[[parameters]]
name = "V"
value = 10

[[parameters]]
name = "kp"
value = 1.0e6

[[derived]]
name = "F0"
value = "2*kp"

[body]
mass = "100"

[[tyres]]
name = "t1"
pair = "t"
contact = { z = -1 }
radial_direction = { y = 1 }
slip_direction = { z = 1 }
stiffness = "kp"
damping = 'kp*1e-3'
preload = "F0"
cornering = { kind = "constant", value = "1e5" }
slip = { kinematics = "given", velocity = """
ydot + 2*y""" }
"#;

    fn mini() -> LoadedSpec {
        load_str("mini.toml", MINI).unwrap()
    }

    /// Asserts message, line and column of a load error of `text`.
    pub(crate) fn assert_error(text: &str, message: &str, line: usize, column: usize) -> SpecError {
        let e = match load_str("t.toml", text) {
            Ok(_) => panic!("expected an error: {message}"),
            Err(e) => e,
        };
        assert_eq!(e.message(), message, "full error: {}", e.render(false));
        let loc = e.location().unwrap();
        assert_eq!(
            (loc.file.as_str(), loc.line, loc.column),
            ("t.toml", line, column),
            "{}",
            e.render(false)
        );
        e
    }

    /// `MINI` with `from` replaced by `to` (which must occur).
    pub(crate) fn edit(from: &str, to: &str) -> String {
        assert!(MINI.contains(from), "{from}");
        MINI.replacen(from, to, 1)
    }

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
        let e = &s.spec.body.mass;
        let err = s.error_at(s.expr_offset(e, 0, 3), "not a symbol", None);
        let loc = err.location().unwrap();
        assert_eq!((loc.line, loc.column), (23, 9));
        assert_eq!(err.to_string(), "mini.toml:23:9: not a symbol");
    }

    #[test]
    fn set_parameter_changes_the_value() {
        let mut s = mini();
        s.set_parameter("kp", 2.0e6).unwrap();
        assert_eq!(s.parameter_value("kp"), Some(2.0e6));
        assert_eq!(s.parameter_value("F0"), None);
        assert_eq!(s.parameter_value("nope"), None);
    }

    #[test]
    fn set_unknown_parameter_suggests_the_nearest() {
        let mut s = mini();
        let e = s.set_parameter("kpp", 1.0).unwrap_err();
        assert_eq!(e.message(), "unknown parameter `kpp`");
        assert_eq!(e.help(), Some("did you mean `kp`?"));
        assert!(e.location().is_none());
        assert_eq!(e.to_string(), "unknown parameter `kpp`");
        let e = s.set_parameter("zzzzzz", 1.0).unwrap_err();
        assert_eq!(e.help(), Some("the parameters are `V`, `kp`"));
    }

    #[test]
    fn set_derived_or_non_finite_is_refused() {
        let mut s = mini();
        let e = s.set_parameter("F0", 1.0).unwrap_err();
        assert_eq!(
            e.message(),
            "`F0` is a derived parameter (`F0 = 2*kp`) and cannot be set"
        );
        let e = s.set_parameter("kp", f64::NAN).unwrap_err();
        assert_eq!(
            e.message(),
            "the value of parameter `kp` must be a finite number, got NaN"
        );
        assert_eq!(s.parameter_value("kp"), Some(1.0e6));
    }

    #[test]
    fn toml_syntax_error() {
        let text = edit("value = 10\n", "value = = 10\n");
        let e = assert_error(&text, "invalid string", 12, 9);
        assert!(e.help().unwrap().contains("expected"), "{:?}", e.help());
    }

    #[test]
    fn unknown_field() {
        let text = edit("value = 10\n", "value = 10\nunits = \"m/s\"\n");
        let e = assert_error(
            &text,
            "unknown field `units`, expected one of `name`, `value`, `unit`, `meaning`",
            13,
            1,
        );
        assert_eq!(e.help(), Some("did you mean `unit`?"));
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
    fn missing_field() {
        let text = edit("stiffness = \"kp\"\n", "");
        let e = assert_error(&text, "missing field `stiffness`", 25, 1);
        assert_eq!(e.help(), Some("add `stiffness = ...` to this table"));
    }

    #[test]
    fn component_must_be_number_or_string() {
        let text = edit("contact = { z = -1 }", "contact = { z = true }");
        assert_error(
            &text,
            "invalid type: boolean `true`, expected a number or an expression string",
            28,
            17,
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
