//! Generated modules of adversarial specs (see `build.rs`): that this crate
//! compiles without warnings is the test that every spec that loads
//! generates valid Rust; the tests below run each model once.

/// Coordinates, inputs, parameters and derived parameters named like the
/// generated code's own names.
pub mod shadowing {
    include!(concat!(env!("OUT_DIR"), "/shadowing.rs"));
}

/// The same vehicle, named `lib`, its description and file name holding
/// newlines and comment and code delimiters.
pub mod header {
    include!(concat!(env!("OUT_DIR"), "/lib.rs"));
}

/// Two bogies of one make whose rotations are named `loop`, `match`, `fn`
/// and `impl`.
pub mod keyword_twin {
    include!(concat!(env!("OUT_DIR"), "/keyword_twin.rs"));
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use runtime::Model;

    /// Every model of a module builds at the spec's parameters and gives a
    /// finite right-hand side and finite tyre outputs at rest.
    macro_rules! runs_once {
        ($m:ident) => {{
            use super::$m::*;
            let params = Params::default();
            let x = [0.0; 6];
            // The input `(w, wdot)`: two per tyre.
            let x_r = [0.0; 6];
            let models: [Box<dyn Model>; 4] = [
                Box::new(Model1::new(params).unwrap()),
                Box::new(Model2::new(params).unwrap()),
                Box::new(Model3::new(params).unwrap()),
                Box::new(Model4::new(params).unwrap()),
            ];
            for m in &models {
                let mut dx = [f64::NAN; 6];
                m.rhs(0.0, &x, &x_r, &mut dx);
                assert!(dx.iter().all(|v| v.is_finite()), "{dx:?}");
                // At rest the preloads balance gravity.
                assert!(dx.iter().all(|v| v.abs() < 1e-9), "{dx:?}");
                let mut out = [runtime::TyreOutput::default(); 3];
                m.tyre_outputs(0.0, &x, &x_r, &mut out);
                assert!(out.iter().all(|o| o.radial_force > 0.0), "{out:?}");
            }
            let matrices = Matrices::new(&params).unwrap();
            assert!(matrices.stiffness[0][0] > 0.0);
            params
        }};
    }

    #[test]
    fn colliding_names_generate_code_that_runs() {
        let params = runs_once!(shadowing);
        // Each name kept its own field: `type` and `type_`, `_` and `__`.
        assert_eq!(params.get("type"), Some(1.0e6));
        assert_eq!(params.get("type_"), Some(3.0e3));
        assert_eq!(params.get("_"), Some(0.75));
        assert_eq!(params.get("__"), Some(0.425));
        assert_eq!(super::shadowing::COORDINATES, ["p", "k", "x_r"]);
        assert_eq!(super::shadowing::SECTION_INPUTS, ["d", "x", "t"]);
    }

    /// Paired and batched code with raw identifiers runs: every model's
    /// right-hand side is finite at rest and at a rolled and yawed state.
    #[test]
    fn keyword_named_rotations_pair_and_batch() {
        use super::keyword_twin::*;
        let n = COORDINATES.len();
        let at = |name: &str| COORDINATES.iter().position(|&c| c == name).unwrap();
        let params = Params::default();
        let models: [Box<dyn Model>; 4] = [
            Box::new(Model1::new(params).unwrap()),
            Box::new(Model2::new(params).unwrap()),
            Box::new(Model3::new(params).unwrap()),
            Box::new(Model4::new(params).unwrap()),
        ];
        let x_r = vec![0.0; INPUTS.len()];
        for m in &models {
            for angle in [0.0, 0.02] {
                let mut x = vec![0.0; 2 * n];
                // The rotations, after the rates.
                x[n + at("loop")] = angle;
                x[n + at("match")] = -angle;
                x[n + at("fn")] = 0.5 * angle;
                x[n + at("impl")] = angle;
                let mut dx = vec![f64::NAN; 2 * n];
                m.rhs(0.0, &x, &x_r, &mut dx);
                assert!(dx.iter().all(|v| v.is_finite()), "{dx:?}");
            }
        }
    }

    #[test]
    fn a_description_with_newlines_stays_in_the_header() {
        runs_once!(header);
    }
}
