//! Moving every span of a template's spec into the byte range that one of
//! its instances occupies in a loaded assembly's span space (docs/spec.md
//! section 10): an instance's items keep pointing into the template's text,
//! and the offset says which instance (and so which file) they belong to.

use crate::types::{
    Body, Component, Coordinate, CorneringLaw, DerivedParameter, Element, ElementValue, Parameter,
    SlipKinematics, Tyre,
};
use std::collections::BTreeMap;
use toml::Spanned;

/// A value whose spans can be moved by a fixed offset.
pub(crate) trait Relocate: Sized {
    /// The value with every span moved `by` bytes.
    fn relocated(self, by: usize) -> Self;
}

/// A leaf without spans.
macro_rules! plain {
    ($($t:ty),*) => {$(
        impl Relocate for $t {
            fn relocated(self, _: usize) -> Self {
                self
            }
        }
    )*};
}
plain!(
    String,
    f64,
    crate::types::Motion,
    crate::types::Axis,
    crate::types::ElementKind,
    crate::types::ContactModel
);

impl<T: Relocate> Relocate for Spanned<T> {
    fn relocated(self, by: usize) -> Self {
        let span = self.span();
        Spanned::new(
            span.start + by..span.end + by,
            self.into_inner().relocated(by),
        )
    }
}

impl<T: Relocate> Relocate for Option<T> {
    fn relocated(self, by: usize) -> Self {
        self.map(|v| v.relocated(by))
    }
}

impl<K: Ord, V: Relocate> Relocate for BTreeMap<K, V> {
    fn relocated(self, by: usize) -> Self {
        self.into_iter()
            .map(|(k, v)| (k, v.relocated(by)))
            .collect()
    }
}

impl Relocate for Component {
    fn relocated(self, by: usize) -> Self {
        match self {
            Component::Number(n) => Component::Number(n.relocated(by)),
            Component::Expr(e) => Component::Expr(e.relocated(by)),
        }
    }
}

impl Relocate for ElementValue {
    fn relocated(self, by: usize) -> Self {
        match self {
            ElementValue::Scalar(e) => ElementValue::Scalar(e.relocated(by)),
            ElementValue::ByAxis(v) => ElementValue::ByAxis(v.relocated(by)),
        }
    }
}

impl Relocate for CorneringLaw {
    fn relocated(self, by: usize) -> Self {
        match self {
            CorneringLaw::Constant { value } => CorneringLaw::Constant {
                value: value.relocated(by),
            },
            CorneringLaw::LoadDependent { c1, c2 } => CorneringLaw::LoadDependent {
                c1: c1.relocated(by),
                c2: c2.relocated(by),
            },
        }
    }
}

impl Relocate for SlipKinematics {
    fn relocated(self, by: usize) -> Self {
        match self {
            SlipKinematics::Rigid => SlipKinematics::Rigid,
            SlipKinematics::Given { velocity } => SlipKinematics::Given {
                velocity: velocity.relocated(by),
            },
        }
    }
}

impl Relocate for Coordinate {
    fn relocated(self, by: usize) -> Self {
        Coordinate {
            name: self.name.relocated(by),
            motion: self.motion.relocated(by),
            axis: self.axis.relocated(by),
            input: self.input.relocated(by),
            body: self.body.relocated(by),
            unit: self.unit,
            meaning: self.meaning,
        }
    }
}

impl Relocate for Parameter {
    fn relocated(self, by: usize) -> Self {
        Parameter {
            name: self.name.relocated(by),
            value: self.value.relocated(by),
            unit: self.unit,
            meaning: self.meaning,
        }
    }
}

impl Relocate for DerivedParameter {
    fn relocated(self, by: usize) -> Self {
        DerivedParameter {
            name: self.name.relocated(by),
            value: self.value.relocated(by),
            unit: self.unit,
            meaning: self.meaning,
        }
    }
}

impl Relocate for Body {
    fn relocated(self, by: usize) -> Self {
        Body {
            name: self.name.relocated(by),
            mass: self.mass.relocated(by),
            inertia: self.inertia.relocated(by),
            position: self.position.relocated(by),
            gravity: self.gravity.relocated(by),
        }
    }
}

impl Relocate for Tyre {
    fn relocated(self, by: usize) -> Self {
        Tyre {
            name: self.name.relocated(by),
            body: self.body.relocated(by),
            heading: self.heading.relocated(by),
            pair: self.pair.relocated(by),
            contact: self.contact.relocated(by),
            radial_direction: self.radial_direction.relocated(by),
            slip_direction: self.slip_direction.relocated(by),
            compression: self.compression.relocated(by),
            stiffness: self.stiffness.relocated(by),
            damping: self.damping.relocated(by),
            preload: self.preload.relocated(by),
            cornering: self.cornering.relocated(by),
            slip: self.slip.relocated(by),
            contact_model: self.contact_model,
        }
    }
}

impl Relocate for Element {
    fn relocated(self, by: usize) -> Self {
        Element {
            name: self.name.relocated(by),
            kind: self.kind.relocated(by),
            body1: self.body1.relocated(by),
            body2: self.body2.relocated(by),
            at: self.at.relocated(by),
            at1: self.at1.relocated(by),
            at2: self.at2.relocated(by),
            axis: self.axis.relocated(by),
            stiffness: self.stiffness.relocated(by),
            damping: self.damping.relocated(by),
            preload: self.preload.relocated(by),
            force: self.force.relocated(by),
            meaning: self.meaning,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_span_of_a_tyre_moves() {
        let spec = crate::testing::mini();
        let tyre = spec.spec.tyres[0].clone();
        let moved = tyre.clone().relocated(1000);
        assert_eq!(moved.name.span().start, tyre.name.span().start + 1000);
        assert_eq!(moved.stiffness.span().end, tyre.stiffness.span().end + 1000);
        assert_eq!(moved.contact.span().start, tyre.contact.span().start + 1000);
        let inner = |t: &Tyre| match t.contact.get_ref().values().next() {
            Some(Component::Number(n)) => n.span().start,
            _ => panic!("a number expected"),
        };
        assert_eq!(inner(&moved), inner(&tyre) + 1000);
        let SlipKinematics::Given { velocity: a } = &moved.slip else {
            panic!("given slip expected")
        };
        let SlipKinematics::Given { velocity: b } = &tyre.slip else {
            panic!("given slip expected")
        };
        assert_eq!(a.span().start, b.span().start + 1000);
        assert_eq!(a.get_ref(), b.get_ref());
    }
}
