//! Benchmarks for the model stage (filled in by the issue that builds it).

fn main() {}
