//! The specs shipped inside the crate.

use crate::diagnostic::SpecError;
use crate::load::{load_str, LoadedSpec};

/// The shipped specs as `(name, TOML text)`. To ship another spec, add its
/// file under `specs/` and one line here.
pub const EMBEDDED_SPECS: &[(&str, &str)] = &[
    ("paper", include_str!("../specs/paper.toml")),
    ("paper_rigid", include_str!("../specs/paper_rigid.toml")),
    ("suspended", include_str!("../specs/suspended.toml")),
    ("full_vehicle", include_str!("../specs/full_vehicle.toml")),
    ("train", include_str!("../specs/train.toml")),
];

/// The embedded specs whose generated code is checked in under
/// `generated/` (`monorail generate` without a spec): all but the train,
/// whose module (four full vehicles) would make every build of the
/// workspace's tests compile some 40 000 more lines; it is generated on
/// demand (`monorail generate train`, the builder) like a user's spec.
pub const CHECKED_IN_SPECS: &[&str] = &["paper", "paper_rigid", "suspended", "full_vehicle"];

/// Loads the embedded spec `name` (reported as `<embedded>/<name>.toml`);
/// `None` if there is no embedded spec of that name.
pub fn embedded_spec(name: &str) -> Option<Result<LoadedSpec, SpecError>> {
    EMBEDDED_SPECS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(n, text)| load_str(&format!("<embedded>/{n}.toml"), text))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::types::{Axis, Component, ContactModel, CorneringLaw, Motion, SlipKinematics};

    fn load(name: &str) -> LoadedSpec {
        match embedded_spec(name) {
            Some(Ok(s)) => s,
            Some(Err(e)) => panic!("{}", e.render(false)),
            None => panic!("no embedded spec {name}"),
        }
    }

    #[test]
    fn every_embedded_spec_loads() {
        for (name, _) in EMBEDDED_SPECS {
            let s = load(name);
            assert_eq!(s.source.name, format!("<embedded>/{name}.toml"));
            assert_eq!(s.spec.name.get_ref(), name);
        }
        assert!(embedded_spec("nope").is_none());
    }

    #[test]
    fn paper_parameters_match_model_md_section_8() {
        for name in ["paper", "paper_rigid"] {
            let s = load(name);
            let expect = [
                ("Vx", 20.0),
                ("M", 14000.0),
                ("Ix", 25000.0),
                ("g", 9.81),
                ("z0", 1.2),
                ("b", 0.25),
                ("B", 0.425),
                ("Hq", 1.5),
                ("Hr", 2.4),
                ("kp", 1.2e6),
                ("cp", 5.0e3),
                ("kq", 1.0e6),
                ("cr", 3.0e3),
                ("c1p", 3.6e5),
                ("c2p", 1.17e5),
                ("c1q", 1.2e5),
                ("c2r", 3.0e4),
                ("kappa", 0.75),
            ];
            for (p, v) in expect {
                assert_eq!(s.parameter_value(p), Some(v), "{name}: {p}");
            }
            assert_eq!(s.spec.speed.get_ref(), "Vx");
            assert_eq!(s.spec.derived.len(), 3);
            assert_eq!(s.spec.derived[0].value.get_ref(), "M*g/2");
        }
    }

    #[test]
    fn paper_structure() {
        let paper = load("paper");
        let rigid = load("paper_rigid");
        for s in [&paper, &rigid] {
            let coords: Vec<_> = s
                .spec
                .coordinates
                .iter()
                .map(|c| {
                    (
                        c.name.get_ref().as_str(),
                        *c.motion.get_ref(),
                        *c.axis.get_ref(),
                    )
                })
                .collect();
            assert_eq!(
                coords,
                [
                    ("y", Motion::Translation, Axis::Y),
                    ("z", Motion::Translation, Axis::Z),
                    ("theta", Motion::Rotation, Axis::X),
                ]
            );
            let tyres: Vec<_> = s
                .spec
                .tyres
                .iter()
                .map(|t| t.name.get_ref().as_str())
                .collect();
            assert_eq!(tyres, ["p1", "p2", "q1", "q2", "r1", "r2"]);
            let q1 = &s.spec.tyres[2];
            match &q1.radial_direction.get_ref()[&Axis::Y] {
                Component::Number(n) => assert_eq!(*n.get_ref(), -1.0),
                Component::Expr(_) => panic!("number expected"),
            }
            match &q1.contact.get_ref()[&Axis::Y] {
                Component::Expr(e) => assert_eq!(e.get_ref(), "-(B + y)"),
                Component::Number(_) => panic!("expression expected"),
            }
            assert!(matches!(q1.cornering, CorneringLaw::LoadDependent { .. }));
            assert_eq!(q1.contact_model, ContactModel::Bilateral);
            assert!(q1.compression.is_none());
        }
        assert!(paper
            .spec
            .tyres
            .iter()
            .all(|t| matches!(t.slip, SlipKinematics::Given { .. })));
        assert!(rigid
            .spec
            .tyres
            .iter()
            .all(|t| matches!(t.slip, SlipKinematics::Rigid)));
        let SlipKinematics::Given { velocity } = &paper.spec.tyres[0].slip else {
            panic!("given expected")
        };
        assert_eq!(
            velocity.get_ref(),
            "ydot - thetadot*(z0 + z + b^2/(z0 + z))"
        );
    }

    #[test]
    fn mutilated_specs_give_errors_not_panics() {
        let text = EMBEDDED_SPECS[0].1;
        let lines: Vec<&str> = text.lines().collect();
        for i in 0..lines.len() {
            let mut cut = lines.clone();
            cut.remove(i);
            if let Err(e) = load_str("cut.toml", &cut.join("\n")) {
                let _ = e.render(false);
            }
        }
        for end in (0..text.len()).step_by(13) {
            if let Some(prefix) = text.get(..end) {
                if let Err(e) = load_str("cut.toml", prefix) {
                    let _ = e.render(false);
                }
            }
        }
    }
}
