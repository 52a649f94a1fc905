//! What generated vehicle models run on: the model interface, an in-process
//! tape evaluator for specs compiled at run time, integrators, guideway inputs,
//! simulation outputs, modal analysis and the tracking of modes over a parameter.

pub mod input;
pub mod integrate;
pub mod locus;
pub mod modal;
pub mod model;
pub mod simulate;
pub mod support;
pub mod tape;

pub use model::{CoordinateInfo, CoordinateMotion, Model, ModelDescription, TyreOutput};
pub use tape::{Op, Tape, TapeModel};
