//! Analyses: one pose (this module's [`pose`]); paths and workspace maps build on it.

pub mod pose;
