//! Numeric checks shared by the loader (on numbers written in the spec) and
//! the generator (on values of expressions at the reference parameters), so
//! that both accept and refuse exactly the same values.

/// Largest accepted `|length - 1|` of a direction vector.
///
/// A direction written with ten significant digits (`0.7071067812`) passes;
/// one rounded to six (`0.707107`, length `1 + 3e-7`) is refused, because the
/// force it carries would be scaled by its length.
pub const UNIT_LENGTH_TOLERANCE: f64 = 1e-9;

/// Why a direction vector is not a unit vector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DirectionFault {
    /// All components are zero: there is no direction to normalise.
    Zero,
    /// The length differs from 1 by more than [`UNIT_LENGTH_TOLERANCE`], or
    /// is not finite.
    NotUnit {
        /// The Euclidean length of the vector.
        length: f64,
    },
}

/// Checks that `components` form a unit vector; `None` when they do.
///
/// A non-finite component gives [`DirectionFault::NotUnit`] with a
/// non-finite length, never a pass.
pub fn direction_fault(components: &[f64]) -> Option<DirectionFault> {
    let length = components.iter().map(|x| x * x).sum::<f64>().sqrt();
    if length == 0.0 {
        return Some(DirectionFault::Zero);
    }
    // Written so that a NaN length fails the check.
    if (length - 1.0).abs() <= UNIT_LENGTH_TOLERANCE {
        None
    } else {
        Some(DirectionFault::NotUnit { length })
    }
}

/// Whether a mass or moment of inertia is acceptable: strictly positive and
/// finite (NaN and infinity are refused).
pub fn is_positive(value: f64) -> bool {
    value > 0.0 && value.is_finite()
}

#[cfg(test)]
// The tests write 1/sqrt(2) rounded on purpose, to probe the tolerance.
#[allow(clippy::approx_constant)]
mod tests {
    use super::*;

    #[test]
    fn unit_vectors_pass_within_the_tolerance() {
        assert_eq!(direction_fault(&[0.0, 0.0, 1.0]), None);
        assert_eq!(direction_fault(&[0.6, -0.8]), None);
        // Hand-normalised to ten digits: length 1 + 2e-11.
        assert_eq!(direction_fault(&[0.7071067812, 0.7071067812]), None);
    }

    #[test]
    fn other_vectors_are_faults() {
        assert_eq!(direction_fault(&[0.0, 0.0]), Some(DirectionFault::Zero));
        assert_eq!(direction_fault(&[]), Some(DirectionFault::Zero));
        assert_eq!(
            direction_fault(&[3.0, 4.0]),
            Some(DirectionFault::NotUnit { length: 5.0 })
        );
        // Six digits: length 1 + 3.1e-7 exceeds the tolerance.
        assert!(direction_fault(&[0.707107, 0.707107]).is_some());
        assert!(matches!(
            direction_fault(&[f64::NAN, 0.0]),
            Some(DirectionFault::NotUnit { length }) if length.is_nan()
        ));
        assert!(direction_fault(&[f64::INFINITY]).is_some());
    }

    #[test]
    fn positivity() {
        assert!(is_positive(1e-30));
        assert!(!is_positive(0.0));
        assert!(!is_positive(-0.0));
        assert!(!is_positive(-1.0));
        assert!(!is_positive(f64::NAN));
        assert!(!is_positive(f64::INFINITY));
    }
}
