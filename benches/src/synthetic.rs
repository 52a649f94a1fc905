//! Synthetic straddle specs with `6 k` tyres for the scaling benchmark.
//!
//! The spec has `k` groups of the six paper tyres (`p1_i, p2_i, q1_i, q2_i,
//! r1_i, r2_i` for group `i`), all at the paper's cross-section geometry and
//! with the paper's slip kinematics. Each group has its own parameters
//! (`kp_i, cp_i, ..., c1r_i, c2r_i`), so no two tyres share an expression and
//! the derivation cannot merge them. Their values are the paper's divided by
//! `k`: stiffness, damping, `c1` and `c2` (hence the guide preloads
//! `c2 tan(asin(kappa)/2)`) all scale by `1 / k`, and the running preload is
//! `M g / (2 k)`, so the total preload still balances gravity and the `k`
//! groups together reproduce the paper vehicle exactly: the `6 k`-tyre model
//! has the same right-hand side as the paper's, which the tests check.

use std::fmt::Write as _;

/// Paper parameters shared by every group: `(name, value, unit)`.
const SHARED: &[(&str, f64, &str)] = &[
    ("Vx", 20.0, "m/s"),
    ("M", 14000.0, "kg"),
    ("Ix", 25000.0, "kg m^2"),
    ("g", 9.81, "m/s^2"),
    ("z0", 1.2, "m"),
    ("b", 0.25, "m"),
    ("B", 0.425, "m"),
    ("Hq", 1.5, "m"),
    ("Hr", 2.4, "m"),
    ("kappa", 0.75, "-"),
];

/// Paper parameters each group has its own copy of, divided by `k`.
const PER_GROUP: &[(&str, f64, &str)] = &[
    ("kp", 1.2e6, "N/m"),
    ("cp", 5.0e3, "N s/m"),
    ("kq", 1.0e6, "N/m"),
    ("cq", 3.0e3, "N s/m"),
    ("kr", 1.0e6, "N/m"),
    ("cr", 3.0e3, "N s/m"),
    ("c1p", 3.6e5, "N/rad"),
    ("c2p", 1.17e5, "N"),
    ("c1q", 1.2e5, "N/rad"),
    ("c2q", 3.0e4, "N"),
    ("c1r", 1.2e5, "N/rad"),
    ("c2r", 3.0e4, "N"),
];

/// One paper tyre: name, pair, contact `(y, z)`, radial direction, slip
/// direction, slip velocity (MODEL.md sections 2 and 4).
struct Layout {
    name: &'static str,
    pair: &'static str,
    contact: &'static str,
    radial: &'static str,
    slip_direction: &'static str,
    velocity: &'static str,
}

const LAYOUT: [Layout; 6] = [
    Layout {
        name: "p1",
        pair: "p",
        contact: r#"{ y = "-b", z = "-(z0 + z)" }"#,
        radial: "{ z = 1 }",
        slip_direction: "{ y = 1 }",
        velocity: "ydot - thetadot*(z0 + z + b^2/(z0 + z))",
    },
    Layout {
        name: "p2",
        pair: "p",
        contact: r#"{ y = "b", z = "-(z0 + z)" }"#,
        radial: "{ z = 1 }",
        slip_direction: "{ y = 1 }",
        velocity: "ydot - thetadot*(z0 + z + b^2/(z0 + z))",
    },
    Layout {
        name: "q1",
        pair: "q",
        contact: r#"{ y = "-(B + y)", z = "-Hq" }"#,
        radial: "{ y = -1 }",
        slip_direction: "{ z = 1 }",
        velocity: "zdot - thetadot*((B + y) + Hq^2/(B + y))",
    },
    Layout {
        name: "q2",
        pair: "q",
        contact: r#"{ y = "B - y", z = "-Hq" }"#,
        radial: "{ y = 1 }",
        slip_direction: "{ z = 1 }",
        velocity: "zdot + thetadot*((B - y) + Hq^2/(B - y))",
    },
    Layout {
        name: "r1",
        pair: "r",
        contact: r#"{ y = "-(B + y)", z = "-Hr" }"#,
        radial: "{ y = -1 }",
        slip_direction: "{ z = 1 }",
        velocity: "zdot - thetadot*((B + y) + Hr^2/(B + y))",
    },
    Layout {
        name: "r2",
        pair: "r",
        contact: r#"{ y = "B - y", z = "-Hr" }"#,
        radial: "{ y = 1 }",
        slip_direction: "{ z = 1 }",
        velocity: "zdot + thetadot*((B - y) + Hr^2/(B - y))",
    },
];

/// The TOML text of the synthetic spec with `groups` groups of six tyres
/// (`6 * groups` tyres), named `straddle_<6 groups>`.
pub fn spec_text(groups: usize) -> String {
    let k = groups.max(1);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Synthetic straddle spec: {k} groups of the six paper tyres."
    );
    let _ = writeln!(s, "name = \"straddle_{}\"", 6 * k);
    let _ = writeln!(
        s,
        "description = \"Synthetic straddle monorail, {} tyres\"",
        6 * k
    );
    s.push_str("speed = \"Vx\"\n\n");
    for (name, motion, axis) in [
        ("y", "translation", "y"),
        ("z", "translation", "z"),
        ("theta", "rotation", "x"),
    ] {
        let _ = writeln!(
            s,
            "[[coordinates]]\nname = \"{name}\"\nmotion = \"{motion}\"\naxis = \"{axis}\"\ninput = \"{name}_r\"\n"
        );
    }
    for &(name, value, unit) in SHARED {
        let _ = writeln!(
            s,
            "[[parameters]]\nname = \"{name}\"\nvalue = {value:?}\nunit = \"{unit}\"\n"
        );
    }
    for i in 1..=k {
        for &(name, value, unit) in PER_GROUP {
            let _ = writeln!(
                s,
                "[[parameters]]\nname = \"{name}_{i}\"\nvalue = {:?}\nunit = \"{unit}\"\n",
                value / k as f64
            );
        }
    }
    let _ = writeln!(
        s,
        "[[derived]]\nname = \"F0_p\"\nvalue = \"M*g/{}\"\nunit = \"N\"\n",
        2 * k
    );
    for i in 1..=k {
        for pair in ["q", "r"] {
            let _ = writeln!(
                s,
                "[[derived]]\nname = \"F0_{pair}_{i}\"\nvalue = \"c2{pair}_{i}*tan(asin(kappa)/2)\"\nunit = \"N\"\n"
            );
        }
    }
    s.push_str("[body]\nmass = \"M\"\ninertia = { x = \"Ix\" }\ngravity = { z = \"-M*g\" }\n\n");
    for i in 1..=k {
        for t in &LAYOUT {
            let pair = t.pair;
            let preload = if pair == "p" {
                "F0_p".to_string()
            } else {
                format!("F0_{pair}_{i}")
            };
            let _ = writeln!(
                s,
                "[[tyres]]\nname = \"{name}_{i}\"\npair = \"{pair}\"\ncontact = {contact}\n\
                 radial_direction = {radial}\nslip_direction = {slip}\n\
                 stiffness = \"k{pair}_{i}\"\ndamping = \"c{pair}_{i}\"\npreload = \"{preload}\"\n\
                 cornering = {{ kind = \"load-dependent\", c1 = \"c1{pair}_{i}\", c2 = \"c2{pair}_{i}\" }}\n\
                 slip = {{ kinematics = \"given\", velocity = \"{velocity}\" }}\n",
                name = t.name,
                contact = t.contact,
                radial = t.radial,
                slip = t.slip_direction,
                velocity = t.velocity,
            );
        }
    }
    s
}

/// The tyre counts of the scaling benchmark.
pub const TYRE_COUNTS: [usize; 5] = [6, 12, 24, 48, 96];

/// The synthetic spec with `tyres` tyres (a multiple of 6), loaded.
pub fn load(tyres: usize) -> Result<model_spec::LoadedSpec, String> {
    model_spec::load_str(&format!("straddle_{tyres}.toml"), &spec_text(tyres / 6))
        .map_err(|e| e.render(false))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{check_states, flatten, relative_difference, Implementations};
    use runtime::{Model, TyreOutput};

    #[test]
    fn every_synthetic_spec_loads_and_derives() {
        for tyres in TYRE_COUNTS {
            let spec = load(tyres).unwrap();
            assert_eq!(spec.spec.tyres.len(), tyres);
            let d = generator::derive(&spec).unwrap();
            assert_eq!(d.vehicle.tyres.len(), tyres);
        }
    }

    #[test]
    fn tyre_names_are_distinct() {
        let spec = load(24).unwrap();
        let mut names: Vec<_> = spec.spec.tyres.iter().map(|t| t.name.get_ref()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), 24);
    }

    #[test]
    fn synthetic_specs_reproduce_the_paper_vehicle() {
        let paper = Implementations::new().unwrap();
        for tyres in [6, 12, 48] {
            let d = generator::derive(&load(tyres).unwrap()).unwrap();
            let tape = generator::tape::tape_model(&d, 4).unwrap();
            for (x, x_r) in check_states(10) {
                let expect = paper.generated.rhs(0.0, &x, &x_r);
                // Tyre `j` is a copy of paper tyre `j % 6`: it sees the same
                // guideway input and rate.
                let u: Vec<f64> = (0..2 * tyres)
                    .map(|j| x_r[(j / tyres) * 6 + (j % tyres) % 6])
                    .collect();
                let mut got = [0.0; 6];
                tape.rhs(0.0, &x, &u, &mut got);
                let diff = relative_difference(&expect, &got);
                assert!(diff < 1e-10, "{tyres} tyres: {diff:e}");
                // Each group carries 1/k of every paper tyre force.
                let mut out = vec![TyreOutput::default(); tyres];
                tape.tyre_outputs(0.0, &x, &u, &mut out);
                let k = (tyres / 6) as f64;
                let scaled: Vec<f64> = flatten(&out[..6]).iter().map(|v| v * k).collect();
                let reference = flatten(&paper.generated.tyre_outputs(0.0, &x, &x_r));
                let diff = relative_difference(&reference, &scaled);
                assert!(diff < 1e-10, "{tyres} tyres, outputs: {diff:e}");
            }
        }
    }

    #[test]
    fn synthetic_specs_generate() {
        let source = crate::generate("straddle_12.toml", &spec_text(2)).unwrap();
        assert!(source.contains("p1_2"));
    }
}
