//! Reliability methods: probabilistic (MCS, importance sampling, subset simulation, FOSM, FORM,
//! SORM, SOFM) and possibilistic (fuzzy α-cuts),
//! and the sensitivities of the error and of the failure probability to the inputs.

pub mod allocate;
pub mod context;
pub mod event;
pub mod form;
pub mod fuzzy;
pub mod gchisq;
pub mod importance;
pub mod mcs;
pub mod methods;
pub mod quadratic;
pub mod result;
pub mod scale;
pub mod sensitivity;
pub mod sorm;
pub mod subset;
pub mod verify;
