//! The four models of the full vehicle and of `twin.toml` (two
//! three-coordinate bogies, a bump stop between them, bushings to the
//! guideway), generated with lanes (the two bogies side by side on two-lane
//! vectors) and without: the tests check that both right-hand sides give
//! the same values bit for bit at random states far from equilibrium, so the
//! lane pass changes the speed and nothing else.

/// With the bogies in two lanes.
#[allow(clippy::all, dead_code)]
pub mod lanes {
    include!(concat!(env!("OUT_DIR"), "/lanes/full_vehicle.rs"));

    /// `twin.toml` with lanes.
    pub mod twin {
        include!(concat!(env!("OUT_DIR"), "/lanes/twin.rs"));
    }
}

/// Scalar code only.
#[allow(clippy::all, dead_code)]
pub mod scalar {
    include!(concat!(env!("OUT_DIR"), "/scalar/full_vehicle.rs"));

    /// `twin.toml` without lanes.
    pub mod twin {
        include!(concat!(env!("OUT_DIR"), "/scalar/twin.rs"));
    }
}

#[cfg(test)]
mod tests {
    use super::{lanes, scalar};

    /// splitmix64 in `[-1, 1)`, so every run checks the same states.
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// Both forms of one model at the same 2 000 states, `$n` coordinates
    /// and `$t` tyres.
    macro_rules! same_bits {
        ($a:path, $b:path, $params_a:path, $params_b:path, $n:literal, $t:literal) => {{
            let with_lanes = <$a>::new(<$params_a>::default());
            let without = <$b>::new(<$params_b>::default());
            let (Ok(a), Ok(b)) = (with_lanes, without) else {
                panic!("the reference parameters build both models");
            };
            let mut u = uniform(0x1A7E5);
            for n in 0..2000 {
                // Angles up to 0.3 rad and rates up to 2 (m or rad)/s,
                // inputs up to 1 cm and 10 cm/s.
                let scale = if n % 2 == 0 { 1.0 } else { 30.0 };
                let x: [f64; 2 * $n] =
                    std::array::from_fn(|k| if k < $n { 0.07 } else { 0.01 } * scale * u());
                let w: [f64; 2 * $t] =
                    std::array::from_fn(|k| if k < $t { 0.01 } else { 0.1 } * u());
                let (xa, xb) = (a.rhs(0.0, &x, &w), b.rhs(0.0, &x, &w));
                assert_eq!(
                    xa.map(f64::to_bits),
                    xb.map(f64::to_bits),
                    "{} state {n}: {xa:?} against {xb:?}",
                    stringify!($a)
                );
            }
        }};
    }

    #[test]
    fn the_lanes_give_the_scalar_codes_bits() {
        use lanes::Params as A;
        use scalar::Params as B;
        same_bits!(lanes::Model1, scalar::Model1, A, B, 15, 20);
        same_bits!(lanes::Model2, scalar::Model2, A, B, 15, 20);
        same_bits!(lanes::Model3, scalar::Model3, A, B, 15, 20);
        same_bits!(lanes::Model4, scalar::Model4, A, B, 15, 20);
    }

    #[test]
    fn the_lanes_give_the_scalar_codes_bits_on_a_second_layout() {
        use lanes::twin::Params as A;
        use scalar::twin::Params as B;
        same_bits!(lanes::twin::Model1, scalar::twin::Model1, A, B, 6, 8);
        same_bits!(lanes::twin::Model2, scalar::twin::Model2, A, B, 6, 8);
        same_bits!(lanes::twin::Model3, scalar::twin::Model3, A, B, 6, 8);
        same_bits!(lanes::twin::Model4, scalar::twin::Model4, A, B, 6, 8);
    }

    /// The lane code is what it says: the shipped full vehicle's bogies do
    /// share lanes.
    #[test]
    fn the_bogies_share_lanes() {
        let source = include_str!(concat!(env!("OUT_DIR"), "/lanes/full_vehicle.rs"));
        let scalar = include_str!(concat!(env!("OUT_DIR"), "/scalar/full_vehicle.rs"));
        // Lane vectors are the `let lN = ...` statements.
        let count = |s: &str| {
            s.lines()
                .filter(|line| {
                    let rest = line.trim_start().strip_prefix("let l").unwrap_or("");
                    rest.starts_with(|c: char| c.is_ascii_digit())
                })
                .count()
        };
        // Model 4's right-hand side alone has about 230.
        assert!(count(source) > 400, "{} lane statements", count(source));
        assert_eq!(count(scalar), 0);
        let twin = include_str!(concat!(env!("OUT_DIR"), "/lanes/twin.rs"));
        assert!(
            count(twin) > 40,
            "{} lane statements in the twin",
            count(twin)
        );
    }
}
