//! Parameter values of a loaded spec: reading them and setting them from
//! the command line (`--set NAME=VALUE`), with errors that say what a name
//! is when it is not a settable parameter.

use crate::diagnostic::SpecError;
use crate::load::LoadedSpec;
use crate::suggest::{list, nearest};
use toml::Spanned;

impl LoadedSpec {
    /// Sets the value of a (non-derived) parameter: the CLI's
    /// `--set NAME=VALUE`.
    ///
    /// Errors (without source span) for a derived parameter (naming the
    /// parameters it is computed from), for a coordinate, its rate or its
    /// input and for a tyre (which are not parameters), for an unknown name (suggesting
    /// only a parameter that is a plausible misspelling), and for a
    /// non-finite value.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), SpecError> {
        if let Some(d) = self.spec.derived.iter().find(|d| d.name.get_ref() == name) {
            let sources = self.parameters_behind(d);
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

    /// What `name` is when it is a name of the spec but not a parameter:
    /// a coordinate, a coordinate's rate or input, or a tyre.
    fn non_parameter(&self, name: &str) -> Option<String> {
        if self.spec.tyres.iter().any(|t| t.name.get_ref() == name) {
            return Some("a tyre".to_string());
        }
        self.spec.coordinates.iter().find_map(|c| {
            let coordinate = c.name.get_ref();
            if coordinate == name {
                Some("a coordinate".to_string())
            } else if format!("{coordinate}dot") == name {
                Some(format!("the rate of coordinate `{coordinate}`"))
            } else if c.input_name() == name {
                Some(format!("the forced input of coordinate `{coordinate}`"))
            } else {
                None
            }
        })
    }

    /// The words of a derived parameter's expression as the flattened spec
    /// names them (an instance's expression reads through its renames).
    fn words_of(&self, d: &crate::types::DerivedParameter) -> Vec<String> {
        identifiers(d.value.get_ref())
            .iter()
            .map(|w| self.resolved_name(d.value.span(), w).to_string())
            .collect()
    }

    /// The plain parameters a derived parameter depends on, through derived
    /// parameters too, in order of first appearance.
    fn parameters_behind(&self, derived: &crate::types::DerivedParameter) -> Vec<&str> {
        let mut found: Vec<&str> = Vec::new();
        let mut pending: Vec<String> = self.words_of(derived);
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
                let mut inner = self.words_of(d);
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
pub(crate) fn identifiers(expression: &str) -> Vec<String> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load_str;
    use crate::testing::{edit, mini};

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
        let e = s.set_parameter("t1", 1.0).unwrap_err();
        assert_eq!(e.message(), "`t1` is a tyre, not a parameter");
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
}
