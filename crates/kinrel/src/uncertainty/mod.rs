//! Uncertain inputs: values as written in studies, probability distributions (with four-moment
//! fits by the Johnson system and by maximum entropy) and fuzzy numbers.

pub mod distribution;
pub mod fuzzy;
pub mod johnson;
pub mod maxent;
pub mod moments;
pub mod value;

pub use value::{Nature, Uncertain};
