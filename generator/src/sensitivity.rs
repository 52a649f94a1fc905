//! Parameter derivatives of model 1's matrices `M`, `Cbar`, `K` (issue 23:
//! eigenvalue sensitivities), differentiated symbolically with the chain
//! rule through the definitions (derived parameters and the cornering
//! stiffnesses at preload depend on the parameters) and compiled to one tape
//! over the parameter vector.

use crate::derive::Derivation;
use crate::symbolic::{Context, ExprId};
use crate::tape::{TapeBuilder, TapeError};
use runtime::Tape;

/// Which of model 1's matrices an entry belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum LinearMatrix {
    /// `M`.
    Mass,
    /// `Cbar = C - C_nc / |Vx|`.
    TotalDamping,
    /// `K`.
    Stiffness,
}

/// `d(M, Cbar, K)/dp` for every plain parameter `p`: the structurally
/// non-zero entries, compiled once (the parameters are the tape's inputs).
#[derive(Debug, Clone)]
pub struct MatrixSensitivities {
    /// The parameters, in the parameter vector's order.
    pub parameters: Vec<String>,
    /// The number of coordinates.
    pub coordinates: usize,
    /// `(parameter, matrix, row, column)` of each output, in output order.
    pub entries: Vec<(usize, LinearMatrix, usize, usize)>,
    tape: Tape,
}

impl MatrixSensitivities {
    /// Differentiates model 1's matrices of `d` with respect to every
    /// parameter.
    pub fn new(d: &Derivation) -> Result<MatrixSensitivities, TapeError> {
        let v = &d.vehicle;
        let mut ctx: Context = v.ctx.clone();
        let parameters: Vec<ExprId> = v.parameters.iter().map(|p| p.symbol).collect();
        let zero = ctx.zero();
        let n = v.coordinates.len();
        let matrices = [
            (LinearMatrix::Mass, &d.linear.mass),
            (LinearMatrix::TotalDamping, &d.linear.total_damping),
            (LinearMatrix::Stiffness, &d.linear.stiffness),
        ];
        let mut entries = Vec::new();
        let mut roots = Vec::new();
        for (k, &p) in parameters.iter().enumerate() {
            // The total derivative of each definition (in dependency order):
            // d(def)/dp = its partial derivative plus the partials through
            // the earlier definitions it reads.
            let mut total: Vec<(ExprId, ExprId)> = Vec::new();
            for def in &d.definitions {
                let mut sum = ctx.diff(def.expr, p);
                for &(symbol, derivative) in &total {
                    if derivative == zero {
                        continue;
                    }
                    let partial = ctx.diff(def.expr, symbol);
                    let term = ctx.mul(partial, derivative);
                    sum = ctx.add(sum, term);
                }
                total.push((def.symbol, sum));
            }
            for (which, matrix) in matrices {
                for (i, row) in matrix.iter().enumerate() {
                    for (j, &e) in row.iter().enumerate() {
                        let mut sum = ctx.diff(e, p);
                        for &(symbol, derivative) in &total {
                            if derivative == zero {
                                continue;
                            }
                            let partial = ctx.diff(e, symbol);
                            if partial == zero {
                                continue;
                            }
                            let term = ctx.mul(partial, derivative);
                            sum = ctx.add(sum, term);
                        }
                        if sum != zero {
                            entries.push((k, which, i, j));
                            roots.push(sum);
                        }
                    }
                }
            }
        }
        let mut b = TapeBuilder::new(&ctx, &parameters);
        for def in &d.definitions {
            let slot = b.compile(def.expr)?;
            b.bind(def.symbol, slot);
        }
        let outputs = roots
            .iter()
            .map(|&e| b.compile(e))
            .collect::<Result<Vec<_>, _>>()?;
        let tape = b.finish(&outputs)?;
        Ok(MatrixSensitivities {
            parameters: v.parameters.iter().map(|p| p.name.clone()).collect(),
            coordinates: n,
            entries,
            tape,
        })
    }

    /// The derivatives at `params`: for each parameter, `(dM, dCbar, dK)`
    /// as dense row-major `n x n` matrices.
    pub fn eval(&self, params: &[f64]) -> Vec<[Vec<Vec<f64>>; 3]> {
        let n = self.coordinates;
        let mut slots = vec![0.0; self.tape.scratch_len()];
        let mut values = vec![0.0; self.entries.len()];
        self.tape.eval(params, &mut slots, &mut values);
        let empty = || vec![vec![0.0; n]; n];
        let mut out: Vec<[Vec<Vec<f64>>; 3]> = (0..self.parameters.len())
            .map(|_| [empty(), empty(), empty()])
            .collect();
        for (&(k, which, i, j), &value) in self.entries.iter().zip(&values) {
            let m = match which {
                LinearMatrix::Mass => 0,
                LinearMatrix::TotalDamping => 1,
                LinearMatrix::Stiffness => 2,
            };
            out[k][m][i][j] = value;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_matrices_have_their_parameter_derivatives_by_hand() {
        // The paper's vehicle (MODEL.md section 2): M = diag(M, M, I), so
        // dM/dM has a 1 at (y, y) and (z, z) and nothing else; the vertical
        // stiffness 2 kp (two running tyres) gives dK/dkp = 2 at (z, z).
        let spec = model_spec::embedded_spec("paper").unwrap().unwrap();
        let d = crate::derive(&spec).unwrap();
        let s = MatrixSensitivities::new(&d).unwrap();
        let params: Vec<f64> = d.vehicle.parameters.iter().map(|p| p.value).collect();
        let all = s.eval(&params);
        let index = |name: &str| s.parameters.iter().position(|p| p == name).unwrap();
        let coordinate = |name: &str| {
            d.vehicle
                .coordinates
                .iter()
                .position(|c| c.name == name)
                .unwrap()
        };
        let (y, z) = (coordinate("y"), coordinate("z"));
        let dm = &all[index("M")][0];
        assert_eq!(dm[y][y], 1.0);
        assert_eq!(dm[z][z], 1.0);
        let nonzero = dm.iter().flatten().filter(|v| **v != 0.0).count();
        assert_eq!(nonzero, 2);
        let dk = &all[index("kp")][2];
        assert_eq!(dk[z][z], 2.0);
    }
}
