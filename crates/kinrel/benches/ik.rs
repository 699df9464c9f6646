//! Benchmarks (filled in with the code they measure).

fn main() {}
