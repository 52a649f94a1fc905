//! The four models of the full vehicle, generated with lanes (the two bogies side by
//! side on two-lane vectors) and without: the tests check that both
//! right-hand sides give the same values bit for bit at random states far
//! from equilibrium, so the lane pass changes the speed and nothing else.

/// With the bogies in two lanes.
#[allow(clippy::all, dead_code)]
pub mod lanes {
    include!(concat!(env!("OUT_DIR"), "/lanes/full_vehicle.rs"));
}

/// Scalar code only.
#[allow(clippy::all, dead_code)]
pub mod scalar {
    include!(concat!(env!("OUT_DIR"), "/scalar/full_vehicle.rs"));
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

    /// Both forms of one model at the same 2 000 states.
    macro_rules! same_bits {
        ($model:ident) => {{
            let with_lanes = lanes::$model::new(lanes::Params::default());
            let without = scalar::$model::new(scalar::Params::default());
            let (Ok(a), Ok(b)) = (with_lanes, without) else {
                panic!("the reference parameters build both models");
            };
            let mut u = uniform(0x1A7E5);
            for n in 0..2000 {
                // Angles up to 0.3 rad and rates up to 2 (m or rad)/s,
                // inputs up to 1 cm and 10 cm/s.
                let scale = if n % 2 == 0 { 1.0 } else { 30.0 };
                let x: [f64; 30] =
                    std::array::from_fn(|k| if k < 15 { 0.07 } else { 0.01 } * scale * u());
                let w: [f64; 40] = std::array::from_fn(|k| if k < 20 { 0.01 } else { 0.1 } * u());
                let (xa, xb) = (a.rhs(0.0, &x, &w), b.rhs(0.0, &x, &w));
                assert_eq!(
                    xa.map(f64::to_bits),
                    xb.map(f64::to_bits),
                    "{} state {n}: {xa:?} against {xb:?}",
                    stringify!($model)
                );
            }
        }};
    }

    #[test]
    fn the_lanes_give_the_scalar_codes_bits() {
        same_bits!(Model1);
        same_bits!(Model2);
        same_bits!(Model3);
        same_bits!(Model4);
    }

    /// The lane code is what it says: the shipped full vehicle's bogies do
    /// share lanes.
    #[test]
    fn the_bogies_share_lanes() {
        let source = include_str!(concat!(env!("OUT_DIR"), "/lanes/full_vehicle.rs"));
        let scalar = include_str!(concat!(env!("OUT_DIR"), "/scalar/full_vehicle.rs"));
        let count = |s: &str| s.matches("lanes::split(").count();
        // Model 4's right-hand side alone pairs about 200 statements.
        assert!(count(source) > 400, "{} lane statements", count(source));
        assert_eq!(count(scalar), 0);
    }
}
