//! TOML syntax and serde errors as diagnostics: the parser's message,
//! reworded where it speaks Rust rather than TOML, its span, and a help line
//! that says how to fix the file.

use crate::diagnostic::SpecError;
use crate::source::SourceFile;
use crate::suggest::nearest;
use std::ops::Range;
use std::sync::Arc;

/// Converts a TOML syntax or serde error into a diagnostic with a help line.
pub(crate) fn toml_error(source: &Arc<SourceFile>, e: &toml::de::Error) -> SpecError {
    let full = e.message().trim_end();
    // Syntax errors come on one line ("invalid basic string, expected `\"`");
    // should a message have more lines, the first is the message and the
    // rest the help.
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
mod tests {
    use crate::load_str;
    use crate::testing::{assert_error, edit};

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
}
