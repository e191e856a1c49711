//! Benchmarks for the frf stage (filled in by the issue that builds it).

fn main() {}
