//! Names a spec may not give its symbols, because the expression language or
//! the derivation already uses them: a symbol so named would be accepted
//! where it is declared and fail (or mean something else) at every use.

/// The functions of the expression language, as written in expressions.
///
/// The generator's parser knows exactly these (its tests check that they
/// agree); no coordinate, input, parameter or derived parameter may be named
/// like one.
pub const FUNCTION_NAMES: [&str; 12] = [
    "sin",
    "cos",
    "tan",
    "asin",
    "acos",
    "atan",
    "sqrt",
    "exp",
    "ln",
    "abs",
    "ramp",
    "heaviside",
];

/// Prefixes of the per-tyre quantities the derivation introduces, each
/// followed by a tyre's name (`dS_p1`, `ks0_p1`), with what they stand for.
pub const TYRE_QUANTITY_PREFIXES: [(&str, &str); 9] = [
    ("dS_", "radial compression"),
    ("dSdot_", "rate of radial compression"),
    ("F_r_", "radial force"),
    ("F_s_", "slip force"),
    ("k_s_", "cornering stiffness"),
    ("V_s_", "slip velocity"),
    ("ks0_", "cornering stiffness at the preload"),
    (
        "w_",
        "guideway input (deviation of its surface along the radial direction)",
    ),
    ("wdot_", "guideway input rate"),
];

/// Why `name` may not name a spec's symbol, given the spec's tyre names, or
/// `None` when it may.
pub(crate) fn reservation<'a>(
    name: &str,
    tyres: impl IntoIterator<Item = &'a str>,
) -> Option<Reservation> {
    if FUNCTION_NAMES.contains(&name) {
        return Some(Reservation::Function);
    }
    for tyre in tyres {
        for (prefix, meaning) in TYRE_QUANTITY_PREFIXES {
            if name.strip_prefix(prefix) == Some(tyre) {
                return Some(Reservation::TyreQuantity {
                    tyre: tyre.to_string(),
                    meaning,
                });
            }
        }
    }
    None
}

/// What a reserved name is used for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Reservation {
    /// A function of the expression language.
    Function,
    /// A quantity the derivation introduces for a tyre.
    TyreQuantity { tyre: String, meaning: &'static str },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn functions_and_tyre_quantities_are_reserved() {
        assert_eq!(reservation("sin", []), Some(Reservation::Function));
        assert_eq!(reservation("heaviside", ["p"]), Some(Reservation::Function));
        assert_eq!(
            reservation("ks0_q1", ["p", "q1"]),
            Some(Reservation::TyreQuantity {
                tyre: "q1".into(),
                meaning: "cornering stiffness at the preload"
            })
        );
        assert!(matches!(
            reservation("dSdot_p", ["p"]),
            Some(Reservation::TyreQuantity {
                meaning: "rate of radial compression",
                ..
            })
        ));
    }

    #[test]
    fn other_names_are_free() {
        // Case matters, and a prefix without a tyre's name is no quantity.
        assert_eq!(reservation("Sin", ["p"]), None);
        assert_eq!(reservation("sinh", ["p"]), None);
        assert_eq!(reservation("dS_q", ["p"]), None);
        assert_eq!(reservation("dS_", ["p"]), None);
        assert_eq!(reservation("F0_p", ["p"]), None);
    }
}
