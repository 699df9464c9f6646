//! Uncertain inputs: values as written in studies, and (later) distributions and fuzzy numbers.

pub mod value;

pub use value::{Nature, Uncertain, UncertainSpec};
