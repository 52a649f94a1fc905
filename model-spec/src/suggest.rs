//! Suggestions for help lines: the nearest name to a misspelt one, and
//! lists of names.

/// The name in `candidates` closest to `name`, if any is close enough to be
/// a plausible misspelling.
pub(crate) fn nearest<'a>(name: &str, candidates: &[&'a str]) -> Option<&'a str> {
    let mut best: Option<(&str, f64)> = None;
    for &c in candidates {
        let score = strsim::jaro_winkler(name, c);
        // One edit is plausible only between names of two characters or
        // more: any one-letter name is one edit from any other (`y`, `M`).
        let short = name.chars().count().min(c.chars().count()) < 2;
        let close = score >= 0.8 || (!short && strsim::levenshtein(name, c) <= 1);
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

/// `` `a`, `b`, `c` ``: names as every diagnostic lists them.
pub fn list<S: AsRef<str>>(names: &[S]) -> String {
    names
        .iter()
        .map(|n| format!("`{}`", n.as_ref()))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_finds_a_misspelling_and_nothing_far() {
        assert_eq!(nearest("kpp", &["V", "kp", "M"]), Some("kp"));
        assert_eq!(nearest("zzzzzz", &["V", "kp"]), None);
        assert_eq!(nearest("x", &[]), None);
        assert_eq!(nearest("y", &["M", "g", "kq"]), None);
        assert_eq!(nearest("kp", &["M", "kq"]), Some("kq"));
    }

    #[test]
    fn list_backticks_and_joins() {
        assert_eq!(list(&["a", "b"]), "`a`, `b`");
        assert_eq!(list::<&str>(&[]), "");
    }
}
