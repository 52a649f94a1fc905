//! The interface every vehicle model implements, generated or tape-evaluated.

use serde::Serialize;

/// How a generalised coordinate moves the body (used to name modes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum CoordinateMotion {
    /// Translation of the CoM along the axis `'x'`, `'y'` or `'z'`.
    Translation(char),
    /// Rotation about the axis `'x'`, `'y'` or `'z'` through the CoM.
    Rotation(char),
}

/// A generalised coordinate as the runtime sees it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoordinateInfo {
    pub name: String,
    pub motion: CoordinateMotion,
    /// Name of the paired forced input (guideway deviation).
    pub input: String,
    /// Name of the body it moves.
    pub body: String,
}

/// Names and layout of a model's vectors. The state is `(qdot, q)` as in the
/// paper's eq. (4): first every coordinate rate, then every coordinate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelDescription {
    /// Name of the spec the model was derived from.
    pub spec: String,
    /// Which of the four tyre models (1-4).
    pub model: u8,
    pub coordinates: Vec<CoordinateInfo>,
    pub tyres: Vec<String>,
    /// Force-element outputs, in output order (a bushing has one per axis,
    /// `<element>_<axis>`).
    pub elements: Vec<String>,
}

impl ModelDescription {
    /// Length of the state vector `X = (qdot, q)`.
    pub fn state_len(&self) -> usize {
        2 * self.coordinates.len()
    }
    /// Length of the forced-input vector `x_r`.
    pub fn input_len(&self) -> usize {
        self.coordinates.len()
    }
    /// Name of state component `k`: `<name>dot` for the rates (`k < n`), the
    /// coordinate name for the displacements, `x[k]` if `k` is out of range.
    pub fn state_name(&self, k: usize) -> String {
        let n = self.coordinates.len();
        match (
            self.coordinates.get(k),
            k.checked_sub(n).and_then(|j| self.coordinates.get(j)),
        ) {
            (Some(c), _) => format!("{}dot", c.name),
            (None, Some(c)) => c.name.clone(),
            (None, None) => format!("x[{k}]"),
        }
    }
}

/// Forces and stiffness of one tyre at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct TyreOutput {
    /// Radial force `F_r` (N), positive in compression, preload included.
    pub radial_force: f64,
    /// Lateral slip force `F_s` (N) along the tyre's slip direction.
    pub lateral_force: f64,
    /// Cornering stiffness `k_s` (N/rad).
    pub cornering_stiffness: f64,
}

/// Deflection, its rate and force of one force element (or one bushing axis).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct ElementOutput {
    /// Deflection (m or rad): shortening of a spring-damper, body 2 relative
    /// to body 1 for a bushing axis or a torsion element.
    pub deflection: f64,
    /// Its rate (m/s or rad/s).
    pub rate: f64,
    /// Force (N) or moment (N m): pushing the ends apart for a spring-damper,
    /// on body 2 along the axis for a bushing or torsion element.
    pub force: f64,
}

impl ElementOutput {
    /// All NaN: what a model reports for an output it cannot compute.
    pub const NAN: ElementOutput = ElementOutput {
        deflection: f64::NAN,
        rate: f64::NAN,
        force: f64::NAN,
    };
}

/// A first-order vehicle model `Xdot = f(t, X, x_r)` with tyre outputs.
pub trait Model {
    /// Names and layout; not on the hot path.
    fn description(&self) -> ModelDescription;
    /// Right-hand side: writes `Xdot` into `dstate`. No heap allocation.
    fn rhs(&self, t: f64, state: &[f64], input: &[f64], dstate: &mut [f64]);
    /// Radial force, slip force and cornering stiffness of every tyre.
    fn tyre_outputs(&self, t: f64, state: &[f64], input: &[f64], out: &mut [TyreOutput]);
    /// Deflection, rate and force of every force element
    /// ([`ModelDescription::elements`]). A model without elements need not
    /// implement it; the default reports NaN for any it is asked for.
    fn element_outputs(&self, t: f64, state: &[f64], input: &[f64], out: &mut [ElementOutput]) {
        let _ = (t, state, input);
        out.fill(ElementOutput::NAN);
    }
}
