//! The spec's unit strings (`"N s/m"`, `"kg m^2"`, `"m/s^2"`) as exponents
//! of the SI base units, for the `<BaseUnit>` of an FMI 2.0 unit definition
//! (FMI 2.0.x section 2.2.2: `kg, m, s, A, K, mol, cd, rad` exponents and a
//! `factor`). Units are products of factors `atom` or `atom^n` (`atom**n`), separated by
//! spaces or `*`; each `/` divides by the factors after it. The atoms are the
//! SI base units, the coherent derived units of the SI Brochure (9th ed.,
//! Table 4) that vehicle specs use, and `deg` (factor pi/180 rad).

/// Exponents of `kg, m, s, A, K, mol, cd, rad` and a factor to SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseUnit {
    pub exponents: [i32; 8],
    pub factor: f64,
}

/// The FMI attribute names of [`BaseUnit::exponents`], in order.
pub const BASE_NAMES: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

fn atom(name: &str) -> Option<BaseUnit> {
    let e = |kg, m, s, a, rad| BaseUnit {
        exponents: [kg, m, s, a, 0, 0, 0, rad],
        factor: 1.0,
    };
    Some(match name {
        "kg" => e(1, 0, 0, 0, 0),
        "m" => e(0, 1, 0, 0, 0),
        "s" => e(0, 0, 1, 0, 0),
        "A" => e(0, 0, 0, 1, 0),
        "K" => BaseUnit {
            exponents: [0, 0, 0, 0, 1, 0, 0, 0],
            factor: 1.0,
        },
        "rad" => e(0, 0, 0, 0, 1),
        "N" => e(1, 1, -2, 0, 0),
        "Pa" => e(1, -1, -2, 0, 0),
        "J" => e(1, 2, -2, 0, 0),
        "W" => e(1, 2, -3, 0, 0),
        "Hz" => e(0, 0, -1, 0, 0),
        "deg" => BaseUnit {
            exponents: [0, 0, 0, 0, 0, 0, 0, 1],
            factor: std::f64::consts::PI / 180.0,
        },
        "1" | "-" => e(0, 0, 0, 0, 0),
        _ => return None,
    })
}

/// One factor `atom` or `atom^n`.
fn factor(text: &str) -> Option<BaseUnit> {
    let (name, power) = match text.split_once('^') {
        Some((name, p)) => (name, p.parse::<i32>().ok()?),
        None => (text, 1),
    };
    let a = atom(name)?;
    Some(BaseUnit {
        exponents: a.exponents.map(|x| x * power),
        factor: a.factor.powi(power),
    })
}

/// The unit `text` in SI base units, or `None` when a factor is not one
/// this parser knows (the unit is then written without a `<BaseUnit>`).
pub fn parse(text: &str) -> Option<BaseUnit> {
    let mut total = BaseUnit {
        exponents: [0; 8],
        factor: 1.0,
    };
    let text = text.trim().replace("**", "^");
    if text.is_empty() {
        return None;
    }
    for (i, part) in text.split('/').enumerate() {
        let sign = if i == 0 { 1 } else { -1 };
        let mut any = false;
        for f in part.split(|c: char| c.is_whitespace() || c == '*') {
            if f.is_empty() {
                continue;
            }
            any = true;
            let u = factor(f)?;
            for (t, x) in total.exponents.iter_mut().zip(u.exponents) {
                *t += sign * x;
            }
            total.factor *= u.factor.powi(sign);
        }
        if !any {
            return None;
        }
    }
    Some(total)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exps(text: &str) -> [i32; 8] {
        parse(text).unwrap().exponents
    }

    #[test]
    fn the_units_of_the_shipped_specs_in_si_base_units() {
        // By hand: N = kg m s^-2.
        assert_eq!(exps("N"), [1, 1, -2, 0, 0, 0, 0, 0]);
        // N s/m = kg s^-1.
        assert_eq!(exps("N s/m"), [1, 0, -1, 0, 0, 0, 0, 0]);
        // N/m = kg s^-2.
        assert_eq!(exps("N/m"), [1, 0, -2, 0, 0, 0, 0, 0]);
        // N/rad = kg m s^-2 rad^-1.
        assert_eq!(exps("N/rad"), [1, 1, -2, 0, 0, 0, 0, -1]);
        assert_eq!(exps("kg m^2"), [1, 2, 0, 0, 0, 0, 0, 0]);
        assert_eq!(exps("m/s^2"), [0, 1, -2, 0, 0, 0, 0, 0]);
        assert_eq!(exps("rad/s"), [0, 0, -1, 0, 0, 0, 0, 1]);
        assert_eq!(exps("-"), [0; 8]);
        assert_eq!(exps("kg*m**2"), [1, 2, 0, 0, 0, 0, 0, 0]);
        let deg = parse("deg/s").unwrap();
        assert_eq!(deg.exponents, [0, 0, -1, 0, 0, 0, 0, 1]);
        assert!((deg.factor - std::f64::consts::PI / 180.0).abs() < 1e-16);
    }

    #[test]
    fn unknown_or_malformed_units_have_no_base_unit() {
        assert_eq!(parse("furlong"), None);
        assert_eq!(parse("m^x"), None);
        assert_eq!(parse("N/"), None);
        assert_eq!(parse(""), None);
    }
}
