//! Analyses: one pose ([`pose`]), a tool path ([`path`]); workspace maps build on them.

pub mod path;
pub mod pose;
pub mod reliability;
pub mod report;
pub mod scenario;
pub mod workspace;
