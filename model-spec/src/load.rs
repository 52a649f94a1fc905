//! Loading a spec from TOML text or a file: parse, deserialize, validate.

use crate::diagnostic::SpecError;
use crate::source::SourceFile;
use crate::suggest::{list, nearest};
use crate::types::{Expr, Spec};
use crate::validate;
use std::ops::Range;
use std::path::Path;
use std::sync::Arc;
use toml::Spanned;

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
    /// Errors (without source span) for a derived parameter (naming the
    /// parameters it is computed from), for a coordinate, its rate or its
    /// input (which are not parameters), for an unknown name (suggesting
    /// only a parameter that is a plausible misspelling), and for a
    /// non-finite value.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), SpecError> {
        if let Some(d) = self.spec.derived.iter().find(|d| d.name.get_ref() == name) {
            let sources = self.parameters_behind(d.value.get_ref());
            let help = match sources.as_slice() {
                [] => "it does not depend on any parameter; edit its expression in the spec"
                    .to_string(),
                [one] => format!("set `{one}`, which it is computed from, instead"),
                many => format!(
                    "set the parameters it is computed from instead: {}",
                    list(many)
                ),
            };
            return Err(SpecError::general(
                format!(
                    "`{name}` is a derived parameter (`{name} = {}`) and cannot be set",
                    d.value.get_ref()
                ),
                Some(help),
            ));
        }
        let names: Vec<&str> = self
            .spec
            .parameters
            .iter()
            .map(|p| p.name.get_ref().as_str())
            .collect();
        if !names.contains(&name) {
            let settable = format!("the parameters that can be set are {}", list(&names));
            if let Some(what) = self.non_parameter(name) {
                return Err(SpecError::general(
                    format!("`{name}` is {what}, not a parameter"),
                    Some(settable),
                ));
            }
            let help = match nearest(name, &names) {
                Some(near) => format!("did you mean `{near}`?"),
                None => settable,
            };
            return Err(SpecError::general(
                format!("unknown parameter `{name}`"),
                Some(help),
            ));
        }
        if !value.is_finite() {
            return Err(SpecError::general(
                format!("the value of parameter `{name}` must be a finite number, got {value}"),
                None,
            ));
        }
        let Some(param) = self
            .spec
            .parameters
            .iter_mut()
            .find(|p| p.name.get_ref() == name)
        else {
            // Checked above: `name` is one of the parameters.
            return Err(SpecError::general(
                format!("unknown parameter `{name}`"),
                None,
            ));
        };
        let span = match &param.value {
            Some(v) => v.span(),
            None => param.name.span(),
        };
        param.value = Some(Spanned::new(span, value));
        Ok(())
    }

    /// What `name` is when it is a symbol of the spec but not a parameter:
    /// a coordinate, a coordinate's rate or a coordinate's input.
    fn non_parameter(&self, name: &str) -> Option<String> {
        self.spec.coordinates.iter().find_map(|c| {
            let coordinate = c.name.get_ref();
            if coordinate == name {
                Some("a coordinate".to_string())
            } else if format!("{coordinate}dot") == name {
                Some(format!("the rate of coordinate `{coordinate}`"))
            } else if c.input.get_ref() == name {
                Some(format!("the forced input of coordinate `{coordinate}`"))
            } else {
                None
            }
        })
    }

    /// The plain parameters an expression depends on, through derived
    /// parameters too, in order of first appearance.
    fn parameters_behind(&self, expression: &str) -> Vec<&str> {
        let mut found: Vec<&str> = Vec::new();
        let mut pending: Vec<String> = identifiers(expression);
        let mut visited: Vec<String> = Vec::new();
        pending.reverse();
        while let Some(word) = pending.pop() {
            if visited.contains(&word) {
                continue;
            }
            visited.push(word.clone());
            if let Some(p) = self
                .spec
                .parameters
                .iter()
                .find(|p| *p.name.get_ref() == word)
            {
                found.push(p.name.get_ref());
            } else if let Some(d) = self.spec.derived.iter().find(|d| *d.name.get_ref() == word) {
                let mut inner = identifiers(d.value.get_ref());
                inner.reverse();
                pending.extend(inner);
            }
        }
        found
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

/// The identifier-like words of an expression (`[A-Za-z_][A-Za-z0-9_]*`),
/// in order; number literals such as `1e5` are not words.
fn identifiers(expression: &str) -> Vec<String> {
    let mut words = Vec::new();
    let mut current = String::new();
    let mut in_number = false;
    for c in expression.chars().chain(std::iter::once(' ')) {
        if c.is_ascii_alphanumeric() || c == '_' {
            if current.is_empty() && !in_number && c.is_ascii_digit() {
                in_number = true;
            }
            if !in_number {
                current.push(c);
            }
        } else {
            // A `.` inside a number (`1.5e3`) keeps it a number.
            if !(in_number && c == '.') {
                in_number = false;
            }
            if !current.is_empty() {
                words.push(std::mem::take(&mut current));
            }
        }
    }
    words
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
    if let Some(e) = control_character_error(source, &message, e.span()) {
        return e;
    }
    let message = clearer_message(message, found.as_deref());
    let help = rest
        .filter(|r| !r.is_empty())
        .or_else(|| help_for(&message));
    match e.span() {
        Some(span) => SpecError::at(source, span, message, help),
        None => SpecError::general(format!("{}: {message}", source.name), help),
    }
}

/// A syntax error caused by a control character (NUL, BEL, DEL, ...), which
/// TOML allows nowhere but as an escape in a basic string: the parser's
/// message ("invalid basic string") would send the user looking for a
/// missing quote.
fn control_character_error(
    source: &Arc<SourceFile>,
    message: &str,
    span: Option<Range<usize>>,
) -> Option<SpecError> {
    let span = span?;
    let c = source.text.get(span.start..)?.chars().next()?;
    if !c.is_control() || matches!(c, '\t' | '\n' | '\r') {
        return None;
    }
    let code = u32::from(c);
    let name = match c {
        '\0' => " (NUL)",
        '\u{7f}' => " (DEL)",
        _ => "",
    };
    let place = if message.contains("string") {
        "a string"
    } else {
        "the file"
    };
    Some(SpecError::at(
        source,
        span.start..span.start + c.len_utf8(),
        format!("{place} contains the control character U+{code:04X}{name}"),
        Some(format!(
            "control characters other than tab are not allowed in TOML text; remove it \
             (a basic string \"...\" may spell it as the escape `\\u{code:04X}`)"
        )),
    ))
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
    if let Some(head) = message.strip_suffix(", expected nothing") {
        return head.to_string();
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
    if message.starts_with("extra `=`") {
        return Some("a key takes one `=` and one value: `key = value`".to_string());
    }
    if message.starts_with("string values must be quoted") {
        return Some("write text, names and expressions in quotes: `key = \"...\"`".to_string());
    }
    if message.starts_with("expected `.`, `=`") || message.starts_with("key with no value") {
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
        assert_eq!(
            e.help(),
            Some("the parameters that can be set are `V`, `kp`")
        );
    }

    #[test]
    fn set_derived_or_non_finite_is_refused() {
        let mut s = mini();
        let e = s.set_parameter("F0", 1.0).unwrap_err();
        assert_eq!(
            e.message(),
            "`F0` is a derived parameter (`F0 = 2*kp`) and cannot be set"
        );
        assert_eq!(
            e.help(),
            Some("set `kp`, which it is computed from, instead")
        );
        let e = s.set_parameter("kp", f64::NAN).unwrap_err();
        assert_eq!(
            e.message(),
            "the value of parameter `kp` must be a finite number, got NaN"
        );
        assert_eq!(s.parameter_value("kp"), Some(1.0e6));
    }

    #[test]
    fn set_derived_names_the_parameters_behind_it() {
        // F1 depends on V directly and on kp through F0; `1e5` and `2.5e-3`
        // are numbers, not names.
        let text = edit(
            "[body]",
            "[[derived]]\nname = \"F1\"\nvalue = \"1e5*F0 + 2.5e-3*V + F0\"\n\n[body]",
        );
        let mut s = load_str("t.toml", &text).unwrap();
        let e = s.set_parameter("F1", 1.0).unwrap_err();
        assert_eq!(
            e.help(),
            Some("set the parameters it is computed from instead: `kp`, `V`")
        );
        let text = edit("value = \"2*kp\"", "value = \"3\"");
        let mut s = load_str("t.toml", &text).unwrap();
        let e = s.set_parameter("F0", 1.0).unwrap_err();
        assert!(e.help().unwrap().starts_with("it does not depend"), "{e:?}");
    }

    #[test]
    fn set_coordinate_rate_or_input_says_what_it_is() {
        let mut s = mini();
        // A one-letter coordinate used to be offered the one-letter
        // parameter `V` as a "misspelling".
        let e = s.set_parameter("y", 1.0).unwrap_err();
        assert_eq!(e.message(), "`y` is a coordinate, not a parameter");
        assert_eq!(
            e.help(),
            Some("the parameters that can be set are `V`, `kp`")
        );
        let e = s.set_parameter("ydot", 1.0).unwrap_err();
        assert_eq!(
            e.message(),
            "`ydot` is the rate of coordinate `y`, not a parameter"
        );
        let e = s.set_parameter("y_r", 1.0).unwrap_err();
        assert_eq!(
            e.message(),
            "`y_r` is the forced input of coordinate `y`, not a parameter"
        );
        let e = s.set_parameter("x", 1.0).unwrap_err();
        assert_eq!(e.message(), "unknown parameter `x`");
        assert_eq!(
            e.help(),
            Some("the parameters that can be set are `V`, `kp`")
        );
    }

    #[test]
    fn identifiers_of_an_expression() {
        assert_eq!(
            identifiers("2*kp + x1/1.5e-3 - sin(_a)"),
            ["kp", "x1", "sin", "_a"]
        );
        assert!(identifiers("1e5 + 2.0E+3").is_empty());
    }

    #[test]
    fn control_character_in_a_string_is_named() {
        // A NUL in a basic string used to get the help "a string must be
        // closed by its quote on the same line".
        let text = edit("name = \"kp\"", "name = \"k\u{0}p\"");
        let e = assert_error(
            &text,
            "a string contains the control character U+0000 (NUL)",
            15,
            10,
        );
        let help = e.help().unwrap();
        assert!(
            help.contains("control characters") && help.contains("`\\u0000`"),
            "{help}"
        );
        assert!(!help.contains("closed"), "{help}");
        // Literal and multi-line strings, and other control characters.
        let text = edit("damping = 'kp*1e-3'", "damping = 'kp*\u{7}1e-3'");
        assert_error(
            &text,
            "a string contains the control character U+0007",
            32,
            15,
        );
        let text = edit("ydot + 2*y", "ydot + \u{7f}2*y");
        assert_error(
            &text,
            "a string contains the control character U+007F (DEL)",
            36,
            8,
        );
        // A tab is allowed in a string.
        let text = edit("stiffness = \"kp\"", "stiffness = \"\tkp\"");
        assert!(load_str("t.toml", &text).is_ok());
        // An unclosed string keeps its help.
        let text = edit("name = \"kp\"", "name = \"kp");
        let e = assert_error(&text, "invalid basic string, expected `\"`", 15, 11);
        assert!(e.help().unwrap().contains("closed"), "{:?}", e.help());
    }

    #[test]
    fn toml_syntax_error() {
        let text = edit("value = 10\n", "value = = 10\n");
        let e = assert_error(&text, "extra `=`", 12, 9);
        assert_eq!(
            e.help(),
            Some("a key takes one `=` and one value: `key = value`")
        );
        let text = edit("value = 10\n", "value 10\n");
        let e = assert_error(&text, "key with no value, expected `=`", 12, 7);
        assert!(
            e.help().unwrap().contains("`key = value`"),
            "{:?}",
            e.help()
        );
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
