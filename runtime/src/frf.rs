//! Frequency response of the linear model
//! `M qdd + Cbar qd + K q = K_input w + C_input wdot` to the tyres'
//! guideway inputs, each tyre meeting the guideway `x_t / Vx` after the CoM
//! (`w_t = e_t exp(-i omega x_t / Vx)` per unit surface amplitude), and the
//! acceleration of points of the body (`a = u_dd + alpha x r`, linearised).

use crate::model::{CoordinateInfo, CoordinateMotion};
use nalgebra::{Complex, DMatrix, DVector};
use thiserror::Error;

/// Why a frequency response cannot be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FrfError {
    /// The dynamic stiffness `K - omega^2 M + i omega Cbar` is singular.
    #[error("the dynamic stiffness is singular at {omega} rad/s (an undamped resonance or a rigid-body mode)")]
    Singular {
        /// The angular frequency (rad/s).
        omega: f64,
    },
    /// The dynamic stiffness or the input forces have entries so large that
    /// the elimination overflows (a frequency or a `1/|Vx|` so large that
    /// `omega^2 M` or `C_nc / |Vx|` leaves the range of `f64`).
    #[error(
        "the dynamic stiffness overflows at {omega:e} rad/s: its largest entry is {largest:e}, and \
         the elimination squares its entries (beyond about 1e154 they overflow)"
    )]
    Overflow {
        /// The angular frequency (rad/s).
        omega: f64,
        /// The largest magnitude among the entries of `K - omega^2 M + i
        /// omega Cbar` and of the input forces.
        largest: f64,
    },
    /// Matrices whose shapes do not fit together.
    #[error("matrix shapes do not fit: {0}")]
    Shape(String),
}

/// Entries of the dynamic stiffness beyond this magnitude (about
/// `sqrt(f64::MAX)`) make a failed elimination an overflow, not a
/// singularity.
pub const OVERFLOW_ENTRY: f64 = 1e154;

/// Model 1 with its input matrices (coordinates x tyres).
#[derive(Debug, Clone, PartialEq)]
pub struct InputSystem {
    /// `M`.
    pub mass: DMatrix<f64>,
    /// `Cbar = C - C_nc / |Vx|`.
    pub damping: DMatrix<f64>,
    /// `K`.
    pub stiffness: DMatrix<f64>,
    /// `K_input = dQ/dw`.
    pub input_stiffness: DMatrix<f64>,
    /// `C_input = dQ/dwdot`.
    pub input_damping: DMatrix<f64>,
}

impl InputSystem {
    /// Checks that the shapes fit: `n x n` and `n x T`.
    pub fn new(
        mass: DMatrix<f64>,
        damping: DMatrix<f64>,
        stiffness: DMatrix<f64>,
        input_stiffness: DMatrix<f64>,
        input_damping: DMatrix<f64>,
    ) -> Result<Self, FrfError> {
        let n = mass.nrows();
        let square = [&mass, &damping, &stiffness]
            .iter()
            .all(|m| m.nrows() == n && m.ncols() == n);
        let t = input_stiffness.ncols();
        if !square
            || input_stiffness.nrows() != n
            || input_damping.shape() != input_stiffness.shape()
        {
            return Err(FrfError::Shape(format!(
                "M {:?}, Cbar {:?}, K {:?}, K_input {:?}, C_input {:?} (want n x n and n x {t})",
                mass.shape(),
                damping.shape(),
                stiffness.shape(),
                input_stiffness.shape(),
                input_damping.shape()
            )));
        }
        Ok(InputSystem {
            mass,
            damping,
            stiffness,
            input_stiffness,
            input_damping,
        })
    }

    /// The coordinates' complex amplitudes `q` under the tyre inputs
    /// `w` (one complex amplitude per tyre) at `omega` (rad/s):
    /// `q = (K - omega^2 M + i omega Cbar)^-1 (K_input + i omega C_input) w`.
    pub fn response(
        &self,
        omega: f64,
        w: &[Complex<f64>],
    ) -> Result<DVector<Complex<f64>>, FrfError> {
        let n = self.mass.nrows();
        if w.len() != self.input_stiffness.ncols() {
            return Err(FrfError::Shape(format!(
                "{} tyre inputs for {} tyres",
                w.len(),
                self.input_stiffness.ncols()
            )));
        }
        let dynamic = DMatrix::from_fn(n, n, |i, j| {
            Complex::new(
                self.stiffness[(i, j)] - omega * omega * self.mass[(i, j)],
                omega * self.damping[(i, j)],
            )
        });
        let force = DVector::from_fn(n, |i, _| {
            w.iter()
                .enumerate()
                .map(|(t, &wt)| {
                    Complex::new(
                        self.input_stiffness[(i, t)],
                        omega * self.input_damping[(i, t)],
                    ) * wt
                })
                .sum::<Complex<f64>>()
        });
        let largest = dynamic
            .iter()
            .chain(force.iter())
            .map(|c| c.re.abs().max(c.im.abs()))
            .fold(
                0.0,
                |a: f64, b| if b.is_nan() { f64::INFINITY } else { a.max(b) },
            );
        let lu = dynamic.lu();
        match lu.solve(&force) {
            Some(q) if q.iter().all(|c| c.re.is_finite() && c.im.is_finite()) => Ok(q),
            _ if largest > OVERFLOW_ENTRY => Err(FrfError::Overflow { omega, largest }),
            _ => Err(FrfError::Singular { omega }),
        }
    }
}

/// The tyre inputs of a unit surface amplitude: `w_t = e_t exp(i omega
/// x_t / Vx)`, with `e_t` the tyre's gain from the surface (a column of the
/// section gain `G` for a cross-section motion, 1 or 0 for a face) and
/// `x_t` its contact's distance ahead of the CoM (m). The delay is relative
/// to the CoM and signed like the speed: running forwards (`Vx > 0`) a tyre
/// ahead (`x > 0`) meets a deviation `x_t / Vx` before the CoM (a phase
/// lead); running backwards (`Vx < 0`, towards `-x`) the tyres behind the
/// CoM meet it first, as [`crate::guideway`] places each tyre at
/// `s0 + Vx t + x_t`.
pub fn delayed_inputs(gains: &[f64], x: &[f64], omega: f64, speed: f64) -> Vec<Complex<f64>> {
    gains
        .iter()
        .zip(x)
        .map(|(&e, &xt)| Complex::from_polar(e, omega * xt / speed))
        .collect()
}

/// The row `a_dir = sum_i row_i qdd_i` of the acceleration along axis `dir`
/// (0, 1, 2 = x, y, z) of the point at `r` from the CoM of the body named
/// `body`: a translation of that body moves it along its axis, a rotation
/// of that body about `e` by `e x r` (linearised); a coordinate of any other
/// body does not move it (its entry is 0), so a point of a car body does
/// not sum the bogies' motion.
pub fn point_row(coordinates: &[CoordinateInfo], body: &str, r: [f64; 3], dir: usize) -> Vec<f64> {
    let axis = |a: char| match a {
        'x' => 0,
        'y' => 1,
        _ => 2,
    };
    coordinates
        .iter()
        .map(|c| {
            if c.body != body {
                return 0.0;
            }
            match c.motion {
                CoordinateMotion::Translation(a) => f64::from(u8::from(axis(a) == dir)),
                CoordinateMotion::Rotation(a) => {
                    let mut e = [0.0; 3];
                    e[axis(a)] = 1.0;
                    let cross = [
                        e[1] * r[2] - e[2] * r[1],
                        e[2] * r[0] - e[0] * r[2],
                        e[0] * r[1] - e[1] * r[0],
                    ];
                    cross[dir.min(2)]
                }
            }
        })
        .collect()
}

/// The acceleration amplitude `row . (-omega^2 q)`.
pub fn acceleration(row: &[f64], q: &DVector<Complex<f64>>, omega: f64) -> Complex<f64> {
    row.iter()
        .zip(q.iter())
        .map(|(&r, &qi)| qi * (-omega * omega * r))
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_mass_on_two_tyres_by_hand() {
        // A mass m on two vertical tyres (k, c each) at x = +-a, heave only:
        // m zdd + 2c zd + 2k z = sum_t (k w_t + c wdot_t). A unit vertical
        // surface amplitude reaches the tyres as exp(-+i omega a / V), so
        // z/w = (k + i omega c)(e^{i omega a/V} + e^{-i omega a/V})
        //       / (2k - omega^2 m + 2 i omega c)
        //     = 2 cos(omega a / V) (k + i omega c) / (2k - omega^2 m + 2 i omega c),
        // zero where the wheelbase filters the wavelength out (cos = 0).
        let (m, k, c, a, v) = (1000.0, 1e5, 2e3, 1.5, 20.0);
        let sys = InputSystem::new(
            DMatrix::from_element(1, 1, m),
            DMatrix::from_element(1, 1, 2.0 * c),
            DMatrix::from_element(1, 1, 2.0 * k),
            DMatrix::from_row_slice(1, 2, &[k, k]),
            DMatrix::from_row_slice(1, 2, &[c, c]),
        )
        .unwrap();
        let coords = [CoordinateInfo {
            name: "z".into(),
            motion: CoordinateMotion::Translation('z'),
            input: "z_r".into(),
            body: "body".into(),
        }];
        let row = point_row(&coords, "body", [0.0; 3], 2);
        assert_eq!(row, vec![1.0]);
        for omega in [
            0.5,
            3.0,
            10.0,
            30.0,
            2.0 * std::f64::consts::PI * 10.0 / 3.0,
        ] {
            let w = delayed_inputs(&[1.0, 1.0], &[a, -a], omega, v);
            let q = sys.response(omega, &w).unwrap();
            let want = Complex::new(k, omega * c) * (2.0 * (omega * a / v).cos())
                / Complex::new(2.0 * k - omega * omega * m, 2.0 * omega * c);
            let scale = 2.0 * Complex::new(k, omega * c).norm()
                / Complex::new(2.0 * k - omega * omega * m, 2.0 * omega * c).norm();
            assert!((q[0] - want).norm() < 1e-12 * scale, "{omega}");
            let acc = acceleration(&row, &q, omega);
            assert!((acc + want * omega * omega).norm() < 1e-12 * scale * omega * omega);
        }
        // omega a / V = pi / 2: the two tyres' inputs cancel.
        let omega = std::f64::consts::FRAC_PI_2 * v / a;
        let q = sys
            .response(omega, &delayed_inputs(&[1.0, 1.0], &[a, -a], omega, v))
            .unwrap();
        assert!(q[0].norm() < 1e-15, "{}", q[0]);
    }

    /// Issue 24: a response that overflows says so (it was blamed on an
    /// undamped resonance), and a truly singular one stays singular.
    #[test]
    fn overflow_is_not_a_resonance() {
        let one = |x: f64| DMatrix::from_element(1, 1, x);
        let sys = InputSystem::new(one(1000.0), one(2e3), one(1e5), one(1e5), one(2e3)).unwrap();
        let w = [Complex::new(1.0, 0.0)];
        // omega = 1e160: omega^2 M is infinite.
        match sys.response(1e160, &w) {
            Err(FrfError::Overflow { largest, .. }) => assert!(largest > OVERFLOW_ENTRY),
            other => panic!("{other:?}"),
        }
        // A damping of 1e305 (C_nc / |Vx| at |Vx| = 1e-300).
        let sys = InputSystem::new(one(1000.0), one(1e305), one(1e5), one(1e5), one(2e3)).unwrap();
        assert!(matches!(
            sys.response(10.0, &w),
            Err(FrfError::Overflow { .. })
        ));
        // No stiffness, no damping: singular at omega = 0.
        let sys = InputSystem::new(one(1000.0), one(0.0), one(0.0), one(1e5), one(0.0)).unwrap();
        assert_eq!(
            sys.response(0.0, &w),
            Err(FrfError::Singular { omega: 0.0 })
        );
    }

    /// Running backwards the delays change sign: the tyre behind the CoM
    /// (x = -a) meets the deviation first, with the lead the front tyre has
    /// running forwards.
    #[test]
    fn delays_follow_the_direction_of_travel() {
        let (a, v, omega) = (1.5, 20.0, 3.0);
        let forward = delayed_inputs(&[1.0, 1.0], &[a, -a], omega, v);
        let backward = delayed_inputs(&[1.0, 1.0], &[a, -a], omega, -v);
        assert!((forward[0].arg() - omega * a / v).abs() < 1e-15);
        assert!((backward[1].arg() - omega * a / v).abs() < 1e-15);
        assert!((backward[0] - forward[1]).norm() < 1e-15);
    }

    #[test]
    fn a_roll_moves_points_off_the_axis() {
        let coords = [
            CoordinateInfo {
                name: "y".into(),
                motion: CoordinateMotion::Translation('y'),
                input: "y_r".into(),
                body: "body".into(),
            },
            CoordinateInfo {
                name: "theta".into(),
                motion: CoordinateMotion::Rotation('x'),
                input: "theta_r".into(),
                body: "body".into(),
            },
        ];
        // A point 1.2 m above the CoM moves by -1.2 theta along y; one at
        // y = 0.5 m moves by 0.5 theta along z.
        assert_eq!(
            point_row(&coords, "body", [0.0, 0.0, 1.2], 1),
            vec![1.0, -1.2]
        );
        assert_eq!(
            point_row(&coords, "body", [0.0, 0.5, 0.0], 2),
            vec![0.0, 0.5]
        );
        let bad = InputSystem::new(
            DMatrix::zeros(2, 2),
            DMatrix::zeros(2, 2),
            DMatrix::zeros(2, 2),
            DMatrix::zeros(2, 3),
            DMatrix::zeros(2, 2),
        );
        assert!(bad.is_err());
    }

    #[test]
    fn a_point_moves_with_its_own_body_only() {
        // Two bodies, each heaving, rolling and pitching: a car body and a
        // bogie under it. The point 2 m ahead of and 0.5 m above the car
        // body's CoM moves vertically by z_c - 2 phi_c (a pitch about +y by
        // e_y x r = (r_z, 0, -r_x)), laterally by -0.5 theta_c
        // (e_x x r = (0, -r_z, r_y)); the bogie's coordinates do not move it.
        // The same point on the bogie moves by the bogie's coordinates alone.
        let coordinate = |name: &str, motion, body: &str| CoordinateInfo {
            name: name.into(),
            motion,
            input: format!("{name}_r"),
            body: body.into(),
        };
        let coords = [
            coordinate("z_c", CoordinateMotion::Translation('z'), "car"),
            coordinate("theta_c", CoordinateMotion::Rotation('x'), "car"),
            coordinate("phi_c", CoordinateMotion::Rotation('y'), "car"),
            coordinate("y_b", CoordinateMotion::Translation('y'), "bogie"),
            coordinate("z_b", CoordinateMotion::Translation('z'), "bogie"),
            coordinate("phi_b", CoordinateMotion::Rotation('y'), "bogie"),
        ];
        let r = [2.0, 0.0, 0.5];
        assert_eq!(
            point_row(&coords, "car", r, 2),
            vec![1.0, 0.0, -2.0, 0.0, 0.0, 0.0]
        );
        assert_eq!(
            point_row(&coords, "car", r, 1),
            vec![0.0, -0.5, 0.0, 0.0, 0.0, 0.0]
        );
        assert_eq!(
            point_row(&coords, "bogie", r, 2),
            vec![0.0, 0.0, 0.0, 0.0, 1.0, -2.0]
        );
        assert_eq!(
            point_row(&coords, "bogie", r, 1),
            vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0]
        );
        // Along x, the pitch moves it by r_z phi.
        assert_eq!(
            point_row(&coords, "car", r, 0),
            vec![0.0, 0.0, 0.5, 0.0, 0.0, 0.0]
        );
        // A body without coordinates: the point does not move.
        assert_eq!(point_row(&coords, "nothing", r, 2), vec![0.0; 6]);
    }
}
