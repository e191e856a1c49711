//! Benchmarks for the spectral stage (filled in by the issue that builds it).

fn main() {}
